"""The command line's names of the library's keywords, in one table.

The library's messages name its keywords (``max_width must be > 0``,
``retry with certify=False``); the command line's user sets options
(``--max-width``, ``--no-certify``). :data:`OPTION_NAMES` maps each keyword a
subcommand sets to its option, and :func:`with_option_names` rewrites a message
with it (by :func:`icropt._messages.rename_keywords`): the errors that
:func:`icropt.cli.main` prints, the batch cluster's, and the readers' messages
and warnings (the subcommands pass the table to the readers as
``option_names``). A new option that a library message may name goes into the
table, nowhere else.

:data:`READER_FLAGS` and :data:`THREE_FINGER_FLAGS` are the other direction for
the options passed through as keywords: flag -> keyword.
"""

from __future__ import annotations

from .._messages import rename_keywords

#: Reader options: command-line flag -> keyword of :func:`icropt.readers.read_outline`.
READER_FLAGS = {
    "--feature": "feature",
    "--pixel-size": "pixel_size",
    "--threshold": "threshold",
    "--invert": "invert",
    "--simplify-px": "simplify_px",
    "--min-feature-px": "min_feature_px",
    "--flatten-tolerance": "flatten_tolerance",
    "--slice-z": "slice_z",
    "--plane-origin": "plane_origin",
    "--plane-normal": "plane_normal",
}
#: The three-finger options: flag -> keyword of :func:`icropt.three_finger_icr`.
THREE_FINGER_FLAGS = {
    "--gap-tol": "gap_tol",
    "--time-limit": "time_limit",
    "--min-separation": "min_separation",
}

#: The library's keyword -> the command line's option, for every keyword that an
#: option sets: how every message the command line prints names it.
OPTION_NAMES = {
    # the problem
    "half_angle_deg": "--half-angle",
    "mu": "--mu",
    "criterion": "--criterion",
    "mode": "--mode",
    "fingers": "--fingers",
    # the readers; --pixel-size 0.2mm gives the image reader its pixel_unit too
    **{key: flag for flag, key in READER_FLAGS.items()},
    "pixel_unit": "--pixel-size",
    # the gripper and the alternatives
    "max_width": "--max-width",
    "finger_radius": "--finger-radius",
    "k": "--top",
    "separation": "--separation",
    # three fingers
    **{key: flag for flag, key in THREE_FINGER_FLAGS.items()},
    # batch and its Dask cluster
    "task_timeout": "--task-timeout",
    "workers": "--workers",
    "connect_timeout": "--connect-timeout",
    "dashboard": "--dashboard",
    "tls_ca_file": "--tls-ca-file",
    "tls_client_cert": "--tls-cert",
    "tls_client_key": "--tls-key",
    # the certificate: the library's messages say how to go without it
    "certify=False": "--no-certify",
}


def with_option_names(message: str) -> str:
    """``message`` with the library's keywords named by their options (:data:`OPTION_NAMES`).

    Examples
    --------
    >>> with_option_names("separation must be a finite length >= 0; got -1.0")
    '--separation must be a finite length >= 0; got -1.0'
    >>> with_option_names("Clarabel failed; retry with certify=False")
    'Clarabel failed; retry with --no-certify'
    """
    return rename_keywords(message, OPTION_NAMES)

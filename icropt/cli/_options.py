"""The command line's names of the library's keywords: the reader options' flags."""

from __future__ import annotations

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
#: How messages name each reader option on the command line (keyword -> flag).
OPTION_NAMES = {key: flag for flag, key in READER_FLAGS.items()}
#: ``--pixel-size 0.2mm`` gives the image reader its ``pixel_unit`` too.
OPTION_NAMES["pixel_unit"] = "--pixel-size"

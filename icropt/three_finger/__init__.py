"""Three-finger independent contact regions with a certified lower bound and a reported gap.

:func:`three_finger_icr` finds three boundary intervals, one per finger, such
that every contact triple is force closure, as long as possible, and bounds the
optimum from above; :class:`ThreeFingerICR` is its result and
:func:`check_certificate` re-checks one. The method is on ``docs/three-finger.md``.
The modules inside are private: ``_closure`` (the three-contact force-closure
test), ``_boundary`` (rings unrolled, with range tables), ``_certify`` (box
certification), ``_bound`` (witnesses and the upper bound), ``_pieces`` (the
corner LP of one edge triple, a start for the search), ``_search`` (the branch
and bound), ``_result`` (the result type) and ``_api``.
"""

from ._api import check_certificate, three_finger_icr
from ._result import STATUSES, ThreeFingerCertificate, ThreeFingerICR

__all__ = [
    "three_finger_icr",
    "check_certificate",
    "ThreeFingerICR",
    "ThreeFingerCertificate",
    "STATUSES",
]

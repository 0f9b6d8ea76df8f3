"""Thesis Table 2.1: the industrial robots of 11 manufacturers, as printed.

Provenance: Djuric 2007 PhD thesis, University of Windsor, Section 2.3, Table 2.1
("Kinematic type classification of robotic systems from 11 different
manufacturers") and the text around it (197 robots, 174 of them PUMA or Fanuc type,
Figure 2.4). The thesis marks each robot's type by its typeface (bold PUMA,
underlined Fanuc, italic other); the available text of the table carries no
typefaces, so only the names are transcribed, column by column as printed.
Private module (leading underscore): not a report section.
"""

from __future__ import annotations

TABLE_2_1: dict[str, tuple[str, ...]] = {
    "ABB": (
        "IRB2400_L", "IRB6000_2.4", "IRB6000_2.8", "IRB6000_3.0", "IRB6400_2.4",
        "IRB6400_2.8", "IRB6400_3.0", "IRB4400_L10", "IRB4400_L30", "IRB3000_10",
        "IRB3400_10", "IRB2400_10", "IRB4400_60", "IRB3200", "IRB1500", "IRB2000",
        "IRB4400_45", "IRB2400_16", "IRB60", "IRB6400_PE", "IRB6600-175_2.8",
        "IRB1000", "IRB140", "IRB1400",
    ),
    "ADEPT": (
        "ADEPT604S", "ADEPT1", "ADEPT3", "ADEPT550", "ADEPT604", "Cobra 600",
    ),
    "COMAU": (
        "SMART H3XL", "SMART M1", "OFFSET", "SMART 3", "SMART M1", "INLINE", "6125",
        "SMART H1", "SMART H1XL", "SMART H2", "SMART H3L",
    ),
    "FANUC": (
        "M6iB", "S420iF 2.85", "S420iW 2.85", "ARCMate120i", "S430iF", "S900iH",
        "S900iL", "S420iL", "S6", "S420iF 3.0", "S430iR", "S420iS", "S420iW 2.4",
        "S900iW", "S430iW", "ARCMate50ii", "ARCMate100iB", "S700", "S500", "S900W",
        "ARCMate120iL", "S900H", "S900L", "M710i", "S430ii", "A520i", "A600",
        "ARCMate100", "ARCMate100i", "LR Mate", "LRMate200i", "LRMate200ii", "M 16iT",
        "M16i", "M16iL", "M6i", "P155", "P200e12L", "P200e12R", "R2000iA 165F",
        "R2000iA 200F", "S200", "S400", "S420FD", "S420iF",
    ),
    "KAWASAKI": (
        "FS 10E", "FS30L", "FS10N", "FS20N", "FS10C", "FS30N", "FS20C", "FS10L",
        "UX150", "FS06N", "UX200", "FS 06L", "FS45N", "FS45C", "ZX165U", "JS30",
        "JS40", "UX70", "KF193", "EE10C", "FA06L", "FA06N", "FA 20N", "JS 5", "JS10",
    ),
    "KUKA": (
        "KR 150-2", "KR 200-2", "KR 150L120-2", "KR 30L15-2", "KR 150L150-2", "KR 6-2",
        "KR 200L120-2", "KR 15-2", "KR 30-2", "KR 45-2", "KR 200L150-2", "KR 125L90-3",
        "KR 15L6-2", "KR125_2", "KR 350L280-2", "KR 150K", "KR 150L110K",
        "KR 150L130K", "KR 125-2", "KR 125-3", "KR 125L100-2", "KR 125L90-2",
    ),
    "MOTOMAN": (
        "K30S", "SK16-6", "SV3XL", "UP165-100", "UP6R", "K3S", "SV3X", "K60CSH",
        "SK45-30", "SK6", "UP6", "SK120-80", "SV3", "SV16-640", "K120S", "SK120-75",
        "SV16-650", "UP50", "UP20", "SK45", "SK120-150", "SK16",
    ),
    "NACHI": (
        "SK120", "UP200", "UP6-C", "UP20M", "SK150", "UP130", "SK16M", "UP165",
        "SV3CR", "K30SH", "K100RSH", "K100S", "K10M", "K10S",
    ),
    "PANASONIC": (
        "SF200", "SF133", "SC35F", "SC80LF", "SC300F", "SC06F", "SC120F", "SC120LF",
        "SC15F", "SF133T", "SF200T",
    ),
    "STAUBLI": (
        "VR120", "VR032", "VR016", "VR008L", "VR004", "VR006", "VR006L", "VR008",
    ),
    "DAIHEN": (
        "RX 90L", "RX 90", "RX 130L", "RX 60", "RX 60L", "PUMA 560", "PUMA 761",
    ),
}
"""Robot names per manufacturer (Table 2.1, both parts), in printed order."""

PRINTED_TOTAL: int = 197
"""Section 2.3: "kinematic structures of 197 different industrial robots"."""
PRINTED_MANUFACTURERS: int = 11
"""Section 2.3: "from 11 different manufacturers"."""
PRINTED_PUMA_FANUC: int = 174
"""Section 2.3: "174 robots are of 6 rotational joints with either PUMA or Fanuc
groups" (the two bars of Figure 2.4)."""

LIBRARY_FILES: dict[str, tuple[str, ...]] = {
    "IRB140": ("abb_irb140",),
    "IRB1400": ("abb_irb1400",),
    "IRB2400_10": ("abb_irb2400_10",),
    "ARCMate120iL": ("fanuc_arcmate120il",),
    "PUMA 560": ("puma560", "puma560_thesis"),
}
"""Table 2.1 names that rpf's robot library models (robot file stems)."""

"""The colours of the course, defined once (colour-blind safe, Okabe-Ito).

Figures and explorers take their colours from here; nothing in this module changes a
matplotlib setting.

Examples
--------
>>> COLORS["arm"], len(JOINT_COLORS), FRAME_COLORS[2] == COLORS["arm"]
('#0072B2', 7, True)
"""

#: Colours used across the course (colour-blind safe, Okabe-Ito).
COLORS = {
    "arm": "#0072B2",
    "arm_alt": "#D55E00",
    "joint": "#222222",
    "tip": "#E69F00",
    "target": "#CC79A7",
    "workspace": "#56B4E9",
    "ok": "#009E73",
}

#: One colour per joint's column (Okabe-Ito, distinct from the arm's blue and the tip's orange).
JOINT_COLORS = ("#009E73", "#CC79A7", "#D55E00", "#56B4E9", "#F0E442", "#999999", "#000000")
VELOCITY_COLOR = "#222222"
CLOUD_COLOR = "#0072B2"
ELLIPSE_COLOR = "#D55E00"
#: Colours of the tool frame's x, y and z axes.
FRAME_COLORS = ("#D55E00", "#009E73", "#0072B2")
#: Default colour of the links (grey, so that the blue z axis of the tool frame stands out).
LINK_COLOR = "#555555"

"""The MediaPipe face mesh's 478 landmarks: the index sets the regions are built from.

Indices are MediaPipe's (the canonical face model's vertex ids, plus the refined irises). "Left"
and "right" are the subject's: the subject's right eye is on the image's left.
"""

SCHEME = "mediapipe-478"
COUNT = 478
IRIS_RIGHT, IRIS_LEFT = 468, 473  # iris centres

RIGHT_EYE = [7, 33, 133, 144, 145, 153, 154, 155, 157, 158, 159, 160, 161, 163, 173, 246]
LEFT_EYE = [249, 263, 362, 373, 374, 380, 381, 382, 384, 385, 386, 387, 388, 390, 398, 466]
RIGHT_BROW = [46, 52, 53, 55, 63, 65, 66, 70, 105, 107]
LEFT_BROW = [276, 282, 283, 285, 293, 295, 296, 300, 334, 336]
LIPS_OUTER = [61, 146, 91, 181, 84, 17, 314, 405, 321, 375, 291, 409, 270, 269, 267, 0, 37, 39, 40, 185]
FACE_OVAL = [
    10,
    338,
    297,
    332,
    284,
    251,
    389,
    356,
    454,
    323,
    361,
    288,
    397,
    365,
    379,
    378,
    400,
    377,
    152,
    148,
    176,
    149,
    150,
    136,
    172,
    58,
    132,
    93,
    234,
    127,
    162,
    21,
    54,
    103,
    67,
    109,
]
FOREHEAD_TOP = [54, 103, 67, 109, 10, 338, 297, 332, 284]  # the oval's upper arc, temple to temple
NOSE_BRIDGE = [168, 6]
NOSTRIL_RIGHT, NOSTRIL_LEFT = [98, 64, 240, 75], [327, 294, 460, 305]
ALA_RIGHT, ALA_LEFT = 129, 358  # the nose wings, where the nasolabial folds start
MOUTH_RIGHT, MOUTH_LEFT = 61, 291
EYE_OUTER_RIGHT, EYE_OUTER_LEFT = 33, 263
EYE_INNER_RIGHT, EYE_INNER_LEFT = 133, 362
LOWER_LIP, CHIN = 17, 152

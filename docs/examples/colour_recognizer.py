"""A recognizer of your own, by path: lit lamps found by colour alone (no learning).

    python -m tlsim.run --perception docs/examples/colour_recognizer.py --perception-arg min_area_px=4

Bright, saturated blobs in the red, yellow and green hue bands become detections; the HD-map
selector then picks the one nearest the governing head's projection. It is a baseline to beat,
not a product: it misses dark heads, confuses tail lights with red lamps and sees nothing at night
that a ViTLR would.
"""

import cv2
import numpy as np

from tlsim.recognition import Detection
from tlsim.signals import SignalState

#: OpenCV hue bands (0-180) of each lamp colour.
HUES = {SignalState.RED: ((0, 8), (172, 180)), SignalState.YELLOW: ((15, 32),), SignalState.GREEN: ((55, 95),)}


class ColourRecognizer:
    name = "colour"

    def __init__(self, min_area_px: int, min_value: int) -> None:
        self.min_area_px, self.min_value = min_area_px, min_value

    def reset(self) -> None:
        pass  # no memory between frames

    def infer(self, frame) -> list[Detection]:
        hsv = cv2.cvtColor(frame.image, cv2.COLOR_RGB2HSV)  # frame.image: (384, 640, 3) uint8 RGB
        bright = (hsv[..., 1] >= 120) & (hsv[..., 2] >= self.min_value)
        out = []
        for state, bands in HUES.items():
            mask = np.zeros(bright.shape, bool)
            for lo, hi in bands:
                mask |= (hsv[..., 0] >= lo) & (hsv[..., 0] <= hi)
            n, _, stats, _ = cv2.connectedComponentsWithStats((mask & bright).astype(np.uint8))
            for x, y, w, h, area in stats[1:n]:
                if area >= self.min_area_px:
                    # A lamp is a third of its head: grow the box to the head's likely size.
                    box = (float(x - w), float(y - h), float(x + 2 * w), float(y + 2 * h))
                    out.append(Detection(box, state, float(min(1.0, area / 50.0))))
        return out


def make_recognizer(min_area_px: int = 4, min_value: int = 200) -> ColourRecognizer:
    return ColourRecognizer(int(min_area_px), int(min_value))

"""Figures: each function takes results from the lower layers and returns a figure.

Nothing here computes physics. Matplotlib runs headless (Agg).
"""

import matplotlib

matplotlib.use("Agg")

"""Plots that redraw figures of the thesis and the paper from their printed numbers."""

from __future__ import annotations

import numpy as np


def plot_type_counts(counts: dict, ax=None, *, title: str = "",
                     ylabel: str = "robots"):
    """Bar chart of counts per category (thesis Figure 2.4).

    ``counts`` maps a category label to a count; each bar is annotated with its
    count and share of the total.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5.0, 3.5))
    labels = list(counts)
    values = np.array([counts[k] for k in labels], dtype=float)
    bars = ax.bar(labels, values)
    total = values.sum()
    for b, v in zip(bars, values, strict=True):
        ax.annotate(f"{v:.0f} ({v / total:.0%})", (b.get_x() + b.get_width() / 2, v),
                    ha="center", va="bottom", fontsize=9)
    ax.set_ylabel(ylabel)
    ax.set_ylim(0, values.max() * 1.15)
    if title:
        ax.set_title(title)
    ax.grid(True, axis="y", alpha=0.3)
    return ax

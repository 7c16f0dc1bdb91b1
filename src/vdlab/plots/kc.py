"""Figures of the K&C rig: the kinematic curves against wheel travel (:func:`vdlab.analysis.kc_rig.kc_curves`).

One figure of five panels, as a K&C report draws them: camber, toe and caster change [deg], half-track change
and longitudinal wheel movement [mm] against wheel travel [mm] (bump positive), the front and the rear left
wheels (the right ones mirror them).
"""

from __future__ import annotations

import numpy as np

__all__ = ["plot_kc_curves"]

PANELS = (("camber", "camber change [deg]", np.degrees), ("toe", "toe change [deg] (toe-in +)", np.degrees),
          ("caster", "caster change [deg]", np.degrees),
          ("half_track_change", "half-track change [mm] (outwards +)", lambda v: 1e3 * v),
          ("wheel_movement", "wheel movement [mm] (forwards +)", lambda v: 1e3 * v))


def plot_kc_curves(curves, title: str = ""):
    """A matplotlib Figure of the five kinematic curves of ``curves`` (a :class:`~vdlab.analysis.kc_rig.KcCurves`)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(11, 6.5))
    travel_mm = 1e3 * curves.travel
    for ax, (name, label, scale) in zip(axes.flat, PANELS):
        values = getattr(curves, name)
        ax.plot(travel_mm, scale(values[:, 0]), label="front left")
        ax.plot(travel_mm, scale(values[:, 2]), "--", label="rear left")
        ax.axhline(0.0, color="0.8", lw=0.8)
        ax.axvline(0.0, color="0.8", lw=0.8)
        ax.set_xlabel("wheel travel [mm] (bump +)")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes.flat[0].legend()
    axes.flat[-1].axis("off")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig

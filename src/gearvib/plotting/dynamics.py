"""Figures of the dynamics: a simulated response's time signal and spectrum, and the model's
coordinates and signs.

:meth:`gearvib.Response.plot` delegates here. The results are taken duck-typed (anything with the
attributes used); this module imports neither them nor matplotlib until a function runs.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import check_integer, check_range

__all__ = ["plot_response", "plot_model"]


def plot_response(
    resp: Any,
    channel: str | None = None,
    *,
    revolutions: float = 2.0,
    fmax: float | None = None,
    harmonics: int = 6,
    axes: Any = None,
) -> Any:
    """Time response (first ``revolutions`` pinion turns) and amplitude spectrum of a channel.

    Parameters
    ----------
    resp : Response
        The simulated response.
    channel : str, optional
        A name accepted by :meth:`Response.channel` (``"dte"``, ``"mesh_force"``, ``"acc_y_p"`` ...);
        by default :attr:`Response.default_channel`.
    revolutions : float
        Pinion revolutions shown in the time panel (> 0).
    fmax : float, optional
        Upper frequency of the spectrum [Hz] (default: ``harmonics + 0.5`` mesh harmonics).
    harmonics : int
        Mesh harmonics marked on the spectrum (>= 1).
    axes : pair of matplotlib Axes, optional
        Where to draw: the time panel, then the spectrum (default: a new figure with two
        panels, one above the other).

    Returns
    -------
    matplotlib.figure.Figure
        The new figure, or the one holding ``axes``.
    """
    from ._figure import axes_grid, figure_of, new_figure

    revolutions = check_range("revolutions", revolutions, 0.0)
    harmonics = check_integer("harmonics", harmonics, 1)
    if fmax is not None:
        fmax = check_range("fmax", fmax, 0.0, unit="Hz")
    if axes is None:
        axes = new_figure(8, 6).subplots(2, 1)
    ax_t, ax_f = axes_grid(axes, (2, 1)).ravel()
    if channel is None:
        channel = resp.default_channel
    x = resp.channel(channel)
    unit = resp.unit(channel)
    fr = resp.metadata.get("shaft_frequency", 1.0)
    fm = resp.metadata.get("mesh_frequency", 1.0)
    sel = resp.time <= revolutions / fr
    scale, prefix = (1e6, "µ") if unit == "m" else (1.0, "")
    ax_t.plot(resp.time[sel] * 1e3, x[sel] * scale, lw=0.8)
    ax_t.set_xlabel("time [ms]")
    name = resp.sensor if channel == "sensor" else channel  # the channel it reads
    ax_t.set_ylabel(f"{name} [{prefix}{unit}]")
    ax_t.grid(alpha=0.3)
    f, a = resp.spectrum(channel)
    top = fmax if fmax is not None else (harmonics + 0.5) * fm
    s = f <= top
    # 120 dB below the strongest line: the numerical floor (1e-20 of it) only hides the lines
    peak = float(np.max(a[s])) if np.any(s) and np.max(a[s]) > 0 else 1.0
    ax_f.semilogy(f[s], np.maximum(a[s], 1e-7 * peak), lw=0.8)
    ax_f.set_ylim(1e-6 * peak, 3 * peak)
    for k in range(1, harmonics + 1):
        ax_f.axvline(k * fm, color="0.7", lw=0.6, ls="--")
    ax_f.set_xlabel("frequency [Hz]  (dashed: mesh harmonics)")
    ax_f.set_ylabel(f"amplitude [{unit}]")
    ax_f.grid(alpha=0.3)
    meta = resp.metadata
    ax_t.set_title(
        f"{meta.get('pinion_teeth')}/{meta.get('gear_teeth')} teeth, "
        f"{meta.get('speed_rpm', 0):g} rpm, {meta.get('torque', 0):g} N m"
        + (f", {meta['faults']}" if meta.get("faults") else ", healthy"),
        fontsize=9,
    )
    return figure_of(ax_t)


def _zigzag(ax, p0, p1, *, turns: int = 5, width: float = 1.6, **kw):
    """A spring from p0 to p1 (drawing units), straight ends and ``turns`` zigzags between."""
    p0 = np.asarray(p0, float)
    p1 = np.asarray(p1, float)
    d = p1 - p0
    length = float(np.hypot(*d))
    u = d / length
    nrm = np.array([-u[1], u[0]])
    t = np.linspace(0.2, 0.8, 2 * turns + 1)
    amp = np.zeros_like(t)
    amp[1:-1:2] = width
    amp[2:-1:2] = -width
    pts = [p0] + [p0 + ti * d + ai * nrm for ti, ai in zip(t, amp, strict=True)] + [p1]
    xy = np.array(pts)
    return ax.plot(xy[:, 0], xy[:, 1], lw=0.9, **kw)[0]


def plot_model(pair: Any = None, ax: Any = None, *, contact: float = 0.8) -> Any:
    """Draw the gear-pair model's coordinates and signs (the convention of
    :mod:`gearvib.dynamics.model`), to scale for ``pair``.

    The frame is the model's: ``y`` along the line of action from the pinion's base-circle
    tangency point T1 towards the gear's, T2; ``x`` normal to it, from the pinion centre towards
    the line; both angles in each gear's own turning sense (the pinion drives, counter-clockwise
    here; the gear turns clockwise). Drawn: base circles (solid), pitch circles (dash-dot), tip
    circles (dotted), the path of contact with the pitch point, a contact point at the fraction
    ``contact`` of the path with the mesh spring and damper and the friction force on the
    pinion, and the supports and coordinates of both gears.

    Parameters
    ----------
    pair : GearPair, optional
        The pair to draw (default: :func:`gearvib.examples.reference_pair`).
    ax : matplotlib Axes, optional
        Where to draw (default: a new figure sized to the drawing).
    contact : float
        Where the drawn contact point lies on the path of contact, as a fraction of its length
        from its start, in [0, 1].

    Returns
    -------
    matplotlib.figure.Figure
        The new figure (the drawing is its one Axes, ``fig.axes[0]``), or the one holding
        ``ax``. Lengths in mm; the path of contact is the line with gid ``"path-of-contact"``.
    """
    from matplotlib.patches import Circle, FancyArrowPatch

    from ._figure import figure_of, new_figure

    if pair is None:
        from ..examples import reference_pair

        pair = reference_pair()
    contact = check_range("contact", contact, 0.0, 1.0, low_inclusive=True, high_inclusive=True)
    mm = 1e3
    rbp, rbg = pair.pinion.base_radius * mm, pair.gear.base_radius * mm
    length = pair.line_of_action_length * mm
    o1 = np.array([0.0, 0.0])
    t1 = np.array([rbp, 0.0])
    t2 = t1 + [0.0, length]
    o2 = t2 + [rbg, 0.0]
    tp, tg = pair.pinion.tip_radius * mm, pair.gear.tip_radius * mm
    u = min(0.75 * rbp, 0.45 * length)  # size of the arrows and symbols
    lim_x = (-tp - 0.6 * u, o2[0] + tg + 0.3 * u)
    lim_y = (min(-tp, o2[1] - tg) - 0.3 * u, o2[1] + tg + 0.3 * u)
    if ax is None:
        aspect = (lim_y[1] - lim_y[0]) / (lim_x[1] - lim_x[0])
        ax = new_figure(8.0, 8.0 * aspect + 0.6).subplots()

    def arrow(p0, p1, colour, **kw):
        ax.add_patch(
            FancyArrowPatch(p0, p1, arrowstyle="-|>", mutation_scale=10, color=colour, **kw)
        )

    def note(text, xy, colour="k", **kw):
        ax.annotate(text, xy, color=colour, **{"fontsize": 8, **kw})

    for centre, gear, colour in ((o1, pair.pinion, "C0"), (o2, pair.gear, "C1")):
        for radius, style in ((gear.base_radius, "-"), (gear.pitch_radius, "-."),
                              (gear.tip_radius, ":")):  # fmt: skip
            ax.add_patch(Circle(centre, radius * mm, fill=False, ls=style, lw=0.8, color=colour))
        ax.plot(*centre, "o", color=colour, ms=4)
    ax.plot(*np.array([o1, t1]).T, color="C0", lw=0.6)
    ax.plot(*np.array([o2, t2]).T, color="C1", lw=0.6)
    ax.plot(*np.array([t1, t2]).T, color="0.55", lw=0.8)
    note("T1", t1 + [0.08 * u, -0.3 * u])
    note("T2", t2 + [-0.45 * u, 0.1 * u])
    s0, s1, sp = pair.s_start * mm, pair.s_end * mm, pair.s_pitch * mm
    ax.plot([rbp, rbp], [s0, s1], color="k", lw=3, solid_capstyle="butt", gid="path-of-contact")
    ax.plot(rbp, sp, "D", color="k", ms=5)
    note("pitch point", (rbp - 0.15 * u, sp), ha="right", va="center")
    note("path of contact", (rbp - 0.15 * u, s0), ha="right", va="center")
    # a contact point P, the mesh spring-damper along the LOA, friction along x
    s = s0 + contact * (s1 - s0)
    p = np.array([rbp, s])
    ax.plot(*p, "o", color="C3", ms=5, zorder=5)
    _zigzag(ax, p, p + [0, 0.9 * u], width=0.12 * u, color="C3")
    note("P: contact at s from T1", p + [0.2 * u, 0.55 * u], "C3")
    note("$k_m(t)$, $c_m$: mesh force $F_p$ along y", p + [0.2 * u, 0.25 * u], "C3")
    sign = 1.0 if s > sp else -1.0
    arrow(p, p + [sign * 0.8 * u, 0], "C2")
    note(r"friction on the pinion $f N_j\,\mathrm{sgn}(H_j)$ (along x)", p + [0.2 * u, -0.3 * u],
         "C2", va="top")  # fmt: skip
    # coordinates, supports and torques at both centres
    for centre, tag, colour in ((o1, "p", "C0"), (o2, "g", "C1")):
        for axis, name in ((np.array([1.0, 0.0]), "x"), (np.array([0.0, 1.0]), "y")):
            tip = centre + 0.8 * u * axis
            arrow(centre, tip, colour, lw=1.0)
            note(f"${name}_{tag}$", tip + 0.06 * u, colour, fontsize=9)
            ground = centre - 0.8 * u * axis
            _zigzag(ax, centre, ground, width=0.1 * u, color="0.35")
            perp = axis[::-1]
            ax.plot(*np.array([ground - 0.2 * u * perp, ground + 0.2 * u * perp]).T,
                    color="0.35", lw=1.5)  # fmt: skip
            where = ground + ([-0.1 * u, 0.3 * u] if name == "x" else [0.3 * u, -0.1 * u])
            note(f"$k_{{{tag}{name}}}, c_{{{tag}{name}}}$", where, "0.35", fontsize=7,
                 ha="right" if name == "x" else "left", va="center")  # fmt: skip
        r = 0.45 * u
        a0, a1 = (-30.0, 60.0) if tag == "p" else (60.0, -30.0)
        start = centre + r * np.array([np.cos(np.radians(a0)), np.sin(np.radians(a0))])
        end = centre + r * np.array([np.cos(np.radians(a1)), np.sin(np.radians(a1))])
        rad = 0.5 if tag == "p" else -0.5
        arrow(start, end, colour, connectionstyle=f"arc3,rad={rad}")
        label = (r"$\theta_p$, $T_p$ (drives, ccw)" if tag == "p"
                 else r"$\theta_g$, $T_g$ (load, cw)")  # fmt: skip
        note(label, centre + [0.45 * u, -0.55 * u], colour, fontsize=9)
    ax.text(
        0.02, 0.02,
        r"mesh deflection $\delta = y_p - y_g + R_{bp}\theta_p - R_{bg}\theta_g$;"
        "\n" r"$F_p = k_m(\delta - e) + c_m(\dot\delta - \dot e)$ acts on the gear along +y,"
        " on the pinion along -y",
        transform=ax.transAxes, fontsize=8, va="bottom",
    )  # fmt: skip
    ax.set_aspect("equal")
    ax.set_xlim(*lim_x)
    ax.set_ylim(*lim_y)
    ax.set_xlabel("x [mm], normal to the line of action")
    ax.set_ylabel("y [mm], along the line of action")
    ax.set_title(
        f"Model coordinates, {pair.pinion.teeth}/{pair.gear.teeth} teeth to scale "
        "(pinion blue, gear orange; base, pitch and tip circles)",
        fontsize=9,
    )
    return figure_of(ax)

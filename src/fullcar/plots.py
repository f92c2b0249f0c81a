"""Figures of the paper reproduction (matplotlib, written as PNG)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # figures are written to files; no display is assumed

import matplotlib.pyplot as plt  # noqa: E402

__all__ = ["paper_figures"]

_LABELS = {
    "y5_ddot": "body acceleration [m/s²]",
    "y7_ddot": "pitch acceleration [rad/s²]",
    "y8_ddot": "seat acceleration [m/s²]",
    "suspension1_travel": "left front working space [m]",
    "suspension2_travel": "right front working space [m]",
}


def _psd_axes(ax, name: str, title: str) -> None:
    unit = _LABELS[name].split("[")[1].rstrip("]")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"PSD [({unit})²/Hz]")
    ax.set_title(title, fontsize="medium")
    ax.grid(True, which="both", lw=0.3)


def paper_figures(results, out: Path) -> list[Path]:
    """Write Figs. 2, 4 and 5 into ``out``; returns the paths."""
    files = []
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for label, response in results.fig2.items():
        style = {"ls": "--"} if label.startswith("7-DOF") else {}
        axes[0].loglog(response.frequency, response.of("y7_ddot"), label=label, **style)
        if "y8_ddot" in response.outputs:
            axes[1].loglog(response.frequency, response.of("y8_ddot"), label=label)
    _psd_axes(axes[0], "y7_ddot", "(a) body pitch acceleration")
    _psd_axes(axes[1], "y8_ddot", "(b) seat acceleration")
    axes[0].legend(fontsize="x-small")
    fig.suptitle(f"Fig. 2 — passive models, ISO class {results.setup.road_class}, {results.setup.speed:g} m/s")
    fig.tight_layout()
    files.append(out / "fig2_model_comparison.png")
    fig.savefig(files[-1], dpi=120)
    plt.close(fig)

    scheme = results.setup.scheme
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for ax, name, title in ((axes[0], "y7_ddot", "(a) body pitch acceleration"), (axes[1], "y8_ddot", "(b) seat acceleration")):
        ax.loglog(results.frequency, results.active_psd[scheme].of(name), "-", label=f"active ({scheme})")
        ax.loglog(results.frequency, results.passive_psd.of(name), "--", label="passive")
        _psd_axes(ax, name, title)
        ax.legend(fontsize="small")
    fig.suptitle("Fig. 4 — active (LQ on the 7-DOF model, road-relative law) and passive, 8-DOF car")
    fig.tight_layout()
    files.append(out / "fig4_active_passive_psd.png")
    fig.savefig(files[-1], dpi=120)
    plt.close(fig)

    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for ax, name, title in zip(axes.flat, ("y5_ddot", "y8_ddot", "suspension1_travel", "suspension2_travel"),
                               ("(a)", "(b)", "(c)", "(d)")):
        ax.plot(results.passive_step.time, results.active_step[scheme].output(name), "-", label=f"active ({scheme})")
        ax.plot(results.passive_step.time, results.passive_step.output(name), "--", label="passive")
        absolute = results.active_step.get(results.absolute_case)
        if absolute is not None:
            ax.plot(absolute.time, absolute.output(name), ":", color="0.4", lw=1,
                    label="paper's u = -Kx (absolute heights, unrealisable)")
        ax.set_ylabel(_LABELS[name])
        ax.set_title(f"{title} {_LABELS[name].split(' [')[0]}", fontsize="medium")
        ax.grid(True, lw=0.3)
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    axes[0, 0].legend(fontsize="small")
    s = results.setup
    fig.suptitle(f"Fig. 5 — {s.step_height * 100:g} cm step under the {s.step_side} wheels at {s.speed:g} m/s")
    fig.tight_layout()
    files.append(out / "fig5_step_response.png")
    fig.savefig(files[-1], dpi=120)
    plt.close(fig)
    return files

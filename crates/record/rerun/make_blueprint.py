"""Writes the shipped Rerun blueprint `singular.rbl` (run: python make_blueprint.py [OUT.rbl]).

The layout, for the application id `singular` that `singular view` converts recordings under:
- left, large: the 3D arm (visual geometry only: the URDF's and the embedded visual meshes; the
  collision geometry stays in the recording, excluded from the view), the desired tool frame as a labelled axis triad, the tip
  (blue) and desired (green) paths and the contact arrows; the mode log below it;
- right, a 2 × 3 grid of plots: σ_min raw and scaled with the singular region in thick red; the
  tracking-error norms; q, q̇ and τ as fractions of their URDF limits with the ±1 limit lines;
  the total contact force.
The time panel starts on `message_log_time`, simulation time as a duration.
"""
import sys

import rerun as rr
import rerun.blueprint as rrb

APPLICATION_ID = "singular"


def blueprint():
    arm = rrb.Spatial3DView(
        name="arm",
        origin="/",
        contents=[
            "+ /**",
            "- /**/collision_geometries/**",
            "- /view/meshes/collision/**",
            "- /view/sigma_min/**",
            "- /view/tracking/**",
            "- /view/joints/**",
            "- /view/contact_force/**",
        ],
        line_grid=rrb.LineGrid3D(visible=True, spacing=0.1),
    )
    log = rrb.TextLogView(name="mode log", origin="/log")
    # Legends bottom right: the σ_min dip (the singular region) is in the middle of the run.
    plot = lambda name, origin: rrb.TimeSeriesView(
        name=name, origin=origin, plot_legend=rrb.PlotLegend(corner="RightBottom", visible=True)
    )
    # No legend on σ_min: the dip into the singular region is where a legend would sit; the
    # title names the colours instead.
    sigma = rrb.TimeSeriesView(
        name="sigma_min: raw (blue), scaled (purple), singular region (red)",
        origin="/view/sigma_min",
        plot_legend=rrb.PlotLegend(visible=False),
    )
    plots = rrb.Grid(
        sigma,
        plot("tracking error", "/view/tracking"),
        plot("q / limits", "/view/joints/position"),
        plot("q-dot / limits", "/view/joints/velocity"),
        plot("tau / limits", "/view/joints/effort"),
        plot("contact force [N]", "/view/contact_force"),
        grid_columns=2,
    )
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(arm, log, row_shares=[4, 1]),
            plots,
            column_shares=[3, 2],
        ),
        rrb.TimePanel(timeline="message_log_time", state="collapsed"),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        auto_views=False,
        auto_layout=False,
    )


if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "singular.rbl"
    blueprint().save(APPLICATION_ID, out)
    print(f"wrote {out} (rerun-sdk {rr.__version__})")

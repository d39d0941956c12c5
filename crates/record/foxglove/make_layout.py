"""Writes `singular_layout.json`, the Foxglove layout for singular recordings of a 6-DOF arm
(run: python3 make_layout.py; no third-party packages needed).

Series indices follow the recording's series order (crates/record/README.md): for m = 6 task
rows, `/singularity.position[6]` is sigma_min and `[10]` the region code; `/tracking_error`
`[3]` is pos_norm and `[7]` rot_norm; `/contacts/force` `[8]` is the total for an arm with 8
links (base, link1..link6, tool, as the shipped arms have).
"""
import json
import sys

JOINTS = 6
CONTACT_TOTAL = 8


def plot(title, paths):
    return {
        "foxglovePanelTitle": title,
        "title": title,
        "paths": [
            {"value": v, "enabled": True, "timestampMethod": "receiveTime", "label": label}
            for v, label in paths
        ],
        "showXAxisLabels": True,
        "showYAxisLabels": True,
        "showLegend": True,
        "legendDisplay": "floating",
        "showPlotValuesInLegend": False,
        "isSynced": True,
        "xAxisVal": "timestamp",
        "sidebarDimension": 240,
    }


def urdf_layer(instance, label, topic, order):
    return {
        "layerId": "foxglove.Urdf",
        "instanceId": instance,
        "label": label,
        "visible": True,
        "frameLocked": True,
        "sourceType": "topic",
        "topic": topic,
        "url": "",
        "filePath": "",
        "parameter": "",
        "framePrefix": "",
        "displayMode": "visual",
        "fallbackColor": "#c8c8c8",
        "showAxis": False,
        "showOutlines": True,
        "opacity": 1,
        "order": order,
    }


def layout():
    three_d = {
        "foxglovePanelTitle": "arm (visual geometry), desired tool frame, contacts",
        "followTf": "world",
        "followMode": "follow-pose",
        "scene": {"transforms": {"showLabel": False, "axisScale": 0.5}},
        "transforms": {"frame:tool_desired": {"visible": True, "showLabel": True}},
        "topics": {
            "/contacts/markers": {"visible": True},
            "/contacts/points": {"visible": True, "colorField": "force", "colorMode": "colormap", "colorMap": "turbo", "pointSize": 8},
        },
        "layers": {
            "grid": {
                "layerId": "foxglove.Grid", "instanceId": "grid", "label": "Grid", "visible": True,
                "frameLocked": True, "frameId": "world", "size": 2, "divisions": 20, "lineWidth": 1,
                "color": "#248eff", "position": [0, 0, 0], "rotation": [0, 0, 0], "order": 1,
            },
            "robot": urdf_layer("robot", "arm (/robot_description)", "/robot_description", 2),
            "environment": urdf_layer("environment", "environment (/env/robot_description)", "/env/robot_description", 3),
        },
        "cameraState": {
            "perspective": True, "distance": 1.9, "phi": 60, "thetaOffset": 45,
            "targetOffset": [0.3, 0, 0.3], "target": [0, 0, 0], "targetOrientation": [0, 0, 0, 1],
            "fovy": 45, "near": 0.01, "far": 5000,
        },
    }
    joints = lambda field: [(f"/joint_states.{field}[{i}]", f"joint{i + 1}") for i in range(JOINTS)]
    config = {
        "3D!arm": three_d,
        "Plot!sigma": plot("sigma_min (raw, scaled) and region code", [
            ("/singularity.position[6]", "sigma_min"),
            ("/singularity/scaled.position[6]", "sigma_min scaled"),
            ("/singularity.position[10]", "region (0 regular, 1 near, 2 singular)"),
        ]),
        "Plot!tracking": plot("tracking error", [
            ("/tracking_error.position[3]", "position [m]"),
            ("/tracking_error.position[7]", "orientation [rad]"),
        ]),
        "Plot!q": plot("q [rad]", joints("position")),
        "Plot!qd": plot("q-dot [rad/s]", joints("velocity")),
        "Plot!tau": plot("tau [N m]", joints("effort")),
        "Plot!force": plot("contact force [N]", [(f"/contacts/force.position[{CONTACT_TOTAL}]", "total")]),
        "RosOut!log": {"foxglovePanelTitle": "mode log (/log)", "searchTerms": [], "minLogLevel": 1, "topicToRender": "/log"},
    }
    row = lambda a, b, pct=50: {"first": a, "second": b, "direction": "row", "splitPercentage": pct}
    col = lambda a, b, pct=50: {"first": a, "second": b, "direction": "column", "splitPercentage": pct}
    tree = row(
        col("3D!arm", "RosOut!log", 78),
        col(
            row("Plot!sigma", "Plot!tracking"),
            col(row("Plot!q", "Plot!qd"), row("Plot!tau", "Plot!force")),
            34,
        ),
        52,
    )
    return {
        "configById": config,
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": {"speed": 1},
        "layout": tree,
    }


if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "singular_layout.json"
    with open(out, "w") as f:
        json.dump(layout(), f, indent=2)
        f.write("\n")
    print(f"wrote {out}")

//! Fixture robots built in code (as URDF text, through the same loader as files).

use crate::{ModelOptions, RobotModel};

/// URDF text of a planar nR arm in the x–y plane: joints about z, links of length `lengths[i]`
/// along x, 1 kg per link with the centre of mass at mid-link (slender-rod inertia), tip link
/// `tool` at the end of the last link.
pub fn planar_urdf(lengths: &[f64]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<robot name=\"planar\">\n  <link name=\"world\"/>\n",
    );
    let mut prev = "world".to_string();
    let mut offset = 0.0;
    for (i, &l) in lengths.iter().enumerate() {
        let link = format!("link{}", i + 1);
        let i_rod = l * l / 12.0;
        s += &format!(
            "  <link name=\"{link}\">\n    <inertial>\n      <origin xyz=\"{h} 0 0\"/>\n      <mass value=\"1\"/>\n      <inertia ixx=\"1e-4\" ixy=\"0\" ixz=\"0\" iyy=\"{i_rod}\" iyz=\"0\" izz=\"{i_rod}\"/>\n    </inertial>\n  </link>\n",
            h = l / 2.0
        );
        s += &format!(
            "  <joint name=\"joint{n}\" type=\"continuous\">\n    <parent link=\"{prev}\"/>\n    <child link=\"{link}\"/>\n    <origin xyz=\"{offset} 0 0\"/>\n    <axis xyz=\"0 0 1\"/>\n    <limit velocity=\"3\" effort=\"50\"/>\n  </joint>\n",
            n = i + 1
        );
        prev = link;
        offset = l;
    }
    s += &format!(
        "  <link name=\"tool\"/>\n  <joint name=\"tool_joint\" type=\"fixed\">\n    <parent link=\"{prev}\"/>\n    <child link=\"tool\"/>\n    <origin xyz=\"{offset} 0 0\"/>\n  </joint>\n</robot>\n"
    );
    s
}

/// The planar 2R with unit links (theory §12 case 11).
pub fn planar_2r() -> RobotModel {
    planar(&[1.0, 1.0])
}

/// A planar arm with the given link lengths.
pub fn planar(lengths: &[f64]) -> RobotModel {
    // the generated text is valid by construction; a failure here is a bug in this file
    RobotModel::from_urdf_str(
        &planar_urdf(lengths),
        "<sample planar>",
        &ModelOptions::default(),
    )
    .unwrap_or_else(|e| panic!("sample planar arm does not compile: {e}"))
}

/// URDF text of a spatial serial chain with `n` revolute joints whose axes cycle through z, y, x
/// with tilted, offset joint origins and rotated inertials: a generic test and scaling fixture.
/// Every third joint is prismatic when `with_prismatic` is set.
pub fn serial_chain_urdf(n: usize, with_prismatic: bool) -> String {
    let mut s =
        format!("<?xml version=\"1.0\"?>\n<robot name=\"chain{n}\">\n  <link name=\"world\"/>\n");
    let mut prev = "world".to_string();
    let axes = ["0 0 1", "0 1 0", "1 0 0", "0 0.6 0.8"];
    for i in 0..n {
        let link = format!("link{}", i + 1);
        let m = 1.0 + 0.1 * (i % 5) as f64;
        s += &format!(
            "  <link name=\"{link}\">\n    <inertial>\n      <origin xyz=\"0.02 0.01 {cz}\" rpy=\"0.3 -0.2 0.1\"/>\n      <mass value=\"{m}\"/>\n      <inertia ixx=\"0.011\" ixy=\"0.001\" ixz=\"-0.0005\" iyy=\"0.009\" iyz=\"0.0007\" izz=\"0.006\"/>\n    </inertial>\n  </link>\n",
            cz = 0.05 + 0.01 * (i % 3) as f64
        );
        let prismatic = with_prismatic && i % 3 == 2;
        let (kind, limit) = if prismatic {
            (
                "prismatic",
                "<limit lower=\"-0.5\" upper=\"0.5\" velocity=\"1\" effort=\"100\"/>",
            )
        } else {
            (
                "revolute",
                "<limit lower=\"-3.14\" upper=\"3.14\" velocity=\"3\" effort=\"50\"/>",
            )
        };
        let z = if i == 0 {
            0.1
        } else {
            0.12 + 0.01 * (i % 4) as f64
        };
        s += &format!(
            "  <joint name=\"joint{k}\" type=\"{kind}\">\n    <parent link=\"{prev}\"/>\n    <child link=\"{link}\"/>\n    <origin xyz=\"0.01 -0.02 {z}\" rpy=\"{r} 0.1 -0.15\"/>\n    <axis xyz=\"{ax}\"/>\n    {limit}\n  </joint>\n",
            k = i + 1,
            r = 0.05 * (i % 3) as f64,
            ax = axes[i % axes.len()]
        );
        prev = link;
    }
    s += &format!(
        "  <link name=\"tool\"/>\n  <joint name=\"tool_joint\" type=\"fixed\">\n    <parent link=\"{prev}\"/>\n    <child link=\"tool\"/>\n    <origin xyz=\"0.03 0 0.08\" rpy=\"0 0.2 0\"/>\n  </joint>\n</robot>\n"
    );
    s
}

/// A generic spatial chain with `n` revolute joints (see [`serial_chain_urdf`]).
pub fn serial_chain(n: usize) -> RobotModel {
    RobotModel::from_urdf_str(
        &serial_chain_urdf(n, false),
        "<sample chain>",
        &ModelOptions::default(),
    )
    .unwrap_or_else(|e| panic!("sample chain does not compile: {e}"))
}

//! Pins `body_poses_upto`: the poses and axes of bodies `0..=last` are the bits a full
//! `forward_kinematics` gives, on every test robot (revolute and prismatic chains) at random
//! states, the bodies past `last` are left as they were, and a wrong `q` or `last` is refused
//! by name.

mod common;
use common::*;
use nalgebra::DVector;
use singular_kinematics::*;

fn bits(kin: &KinematicsData, i: usize) -> Vec<u64> {
    let mut v: Vec<u64> = kin.body_rot[i].iter().map(|x| x.to_bits()).collect();
    v.extend(kin.body_pos[i].iter().map(|x| x.to_bits()));
    v.extend(kin.axis_world[i].iter().map(|x| x.to_bits()));
    v
}

#[test]
fn the_prefix_is_the_full_forward_kinematics_bit_for_bit() {
    let mut rng = Rng(0x005e_ed0f_f00d);
    for (name, model) in all_robots() {
        let n = model.dof();
        let mut full = KinematicsData::new(&model);
        let mut part = KinematicsData::new(&model);
        for _ in 0..50 {
            let q = rng.q(&model);
            forward_kinematics(&model, &mut full, &q);
            for last in 0..n {
                // start from a different state, so stale bodies show
                forward_kinematics(&model, &mut part, &DVector::from_element(n, 0.3));
                let before: Vec<Vec<u64>> = (0..n).map(|i| bits(&part, i)).collect();
                body_poses_upto(&model, &mut part, &q, last);
                for i in 0..n {
                    if i <= last {
                        assert_eq!(
                            bits(&part, i),
                            bits(&full, i),
                            "{name}: body {i}, last {last}"
                        );
                    } else {
                        assert_eq!(
                            bits(&part, i),
                            before[i],
                            "{name}: body {i} moved, last {last}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn a_wrong_q_or_last_is_refused_by_name() {
    let model = ntu_ideal();
    let n = model.dof();
    for (q, last, name) in [
        (DVector::zeros(n - 1), 0, "q:"),
        (DVector::zeros(n), n, "last:"),
    ] {
        let m = model.clone();
        let err = std::panic::catch_unwind(move || {
            body_poses_upto(&m, &mut KinematicsData::new(&m), &q, last);
        })
        .expect_err("must panic");
        let msg = err
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| err.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        assert!(msg.contains(name), "message {msg:?} does not name {name}");
    }
}

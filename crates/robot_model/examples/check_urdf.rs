//! Loads a URDF and prints the model summary or the error: `cargo run -p singular-model --example check_urdf -- FILE [TIP]`.
fn main() {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: check_urdf FILE [TIP]");
        std::process::exit(2);
    };
    let opts = singular_model::ModelOptions {
        tip: args.next(),
        ..Default::default()
    };
    match singular_model::RobotModel::from_file(&path, &opts) {
        Ok(m) => println!(
            "{}: {} dof, tip {}, reach {:.4} m",
            m.name(),
            m.dof(),
            m.link(m.tip()).name,
            m.reach()
        ),
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
}

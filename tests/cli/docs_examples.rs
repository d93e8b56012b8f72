//! The documented examples: the library example's RC step against its closed
//! form, and an example in every subcommand's `--help`.

#[allow(dead_code)]
#[path = "../../examples/library.rs"]
mod library;

#[test]
fn library_example_matches_closed_form() {
    let (times, values) = library::rc_step().expect("transient");
    let rc = library::R * library::C;
    for m in [0.5, 1.0, 2.0, 3.0, 4.0] {
        let t = m * rc;
        let got = library::value_at(&times, &values, t);
        let want = 1.0 - (-t / rc).exp();
        assert!((got - want).abs() < 1e-3, "t = {m} RC: {got} vs {want}");
    }
}

#[test]
fn every_subcommand_help_has_an_example() {
    for sub in [
        &["run"][..],
        &["fresp"],
        &["gen"],
        &["gen", "chain"],
        &["duffing"],
        &["hb"],
        &["fourier"],
        &["plot"],
        &["merge"],
        &["slurm"],
        &["slurm", "submit"],
        &["slurm", "status"],
        &["slurm", "resume"],
        &["slurm", "merge"],
    ] {
        let out = crate::common::resona()
            .args(sub)
            .arg("--help")
            .output()
            .expect("run resona");
        assert!(out.status.success(), "{sub:?} --help failed");
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            text.contains("Example"),
            "`resona {} --help` shows no example:\n{text}",
            sub.join(" ")
        );
    }
}

#[test]
fn quiet_and_verbose_flags_are_accepted() {
    for sub in ["run", "fresp", "duffing"] {
        let out = crate::common::resona()
            .args([sub, "--help"])
            .output()
            .expect("run resona");
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            text.contains("--quiet") && text.contains("--verbose"),
            "{sub}"
        );
    }
}

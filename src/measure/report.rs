//! Measurement results printed as ngspice 39 prints them, and written as CSV.
//!
//! Per analysis a heading (`  Measurements for Transient Analysis`), then one line per
//! measurement, the name left-aligned in 20 columns:
//!
//! ```text
//! trise               =  2.197224e-03 targ=  2.302586e-03 trig=  1.053611e-04
//! thalf               =   6.93148e-04
//! vmax                =  9.999546e-01 at=  1.000000e-02
//! s_rms               =   8.66025e-01 from=  1.00000e-03 to=  3.00000e-03
//! tau_est             =  1.00000e-03
//! never               =   failed
//! ```
//!
//! The number formats are ngspice's: `%e` (6 decimals) for TRIG/TARG, FIND, DERIV,
//! AVG, MIN, MAX, PP; `%.5e` for WHEN, RMS, INTEG and PARAM. ngspice prints a failed
//! non-PARAM measurement nowhere on standard output; Resona prints `failed` for every
//! failed one, as ngspice does for PARAM, and its reason on standard error.

use super::{MeasAnalysis, MeasResult, MeasStat, Measured};
use crate::output::cfmt::c_e;
use crate::output::format_number;
use std::io::Write;

/// The heading ngspice prints before an analysis' measurements.
pub fn heading(analysis: MeasAnalysis) -> &'static str {
    match analysis {
        MeasAnalysis::Tran => "  Measurements for Transient Analysis",
        MeasAnalysis::Ac => "  Measurements for AC Analysis",
        MeasAnalysis::Dc => "  Measurements for DC Analysis",
    }
}

/// One result line, without its newline.
pub fn line(r: &MeasResult) -> String {
    let name = format!("{:<20}=", r.name);
    let Ok(m) = &r.outcome else {
        return format!("{name}   failed");
    };
    let e6 = |v: f64| c_e(v, 6);
    let e5 = |v: f64| c_e(v, 5);
    match *m {
        Measured::Interval { value, trig, targ } => {
            format!(
                "{name}  {} targ=  {} trig=  {}",
                e6(value),
                e6(targ),
                e6(trig)
            )
        }
        Measured::When { at } => format!("{name}   {}", e5(at)),
        Measured::Find { value, .. } | Measured::Deriv { value, .. } => {
            format!("{name}  {}", e6(value))
        }
        Measured::Param { value } => format!("{name}  {}", e5(value)),
        Measured::Stat {
            stat,
            value,
            from,
            to,
            at,
            with,
        } => match stat {
            MeasStat::Rms | MeasStat::Integ => {
                format!("{name}   {} from=  {} to=  {}", e5(value), e5(from), e5(to))
            }
            MeasStat::Avg | MeasStat::Pp => {
                format!("{name}  {} from=  {} to=  {}", e6(value), e6(from), e6(to))
            }
            MeasStat::Min | MeasStat::Max | MeasStat::LocalMax(_) | MeasStat::LocalMin(_) => {
                format!("{name}  {} at=  {}", e6(value), e6(at.unwrap_or(f64::NAN)))
            }
            MeasStat::MinAt
            | MeasStat::MaxAt
            | MeasStat::LocalMaxAt(_)
            | MeasStat::LocalMinAt(_) => {
                format!(
                    "{name}  {} with=  {}",
                    e6(value),
                    e6(with.unwrap_or(f64::NAN))
                )
            }
        },
    }
}

/// The block ngspice prints after an analysis: a blank line, the heading, a blank
/// line, the result lines, a blank line.
pub fn print(
    w: &mut dyn Write,
    analysis: MeasAnalysis,
    results: &[MeasResult],
) -> std::io::Result<()> {
    writeln!(w, "\n{}\n", heading(analysis))?;
    for r in results {
        writeln!(w, "{}", line(r))?;
    }
    writeln!(w)
}

/// The CSV header of [`write_csv`].
pub const CSV_HEADER: &str = "analysis,name,value,at,from,to,trig,targ,error";

/// Writes results as CSV (`FILE.meas.csv`): one row per measurement, columns
/// [`CSV_HEADER`]. `value` is the measurement's result (for WHEN the abscissa); `at`
/// the abscissa of a FIND, DERIV or extremum; `from`/`to` a statistic's window;
/// `trig`/`targ` the points of TRIG/TARG; `error` why a failed one failed (its `value`
/// then empty). Numbers round-trip (`2.1972245773362196e-3`).
pub fn write_csv(
    w: &mut dyn Write,
    header: bool,
    analysis: MeasAnalysis,
    results: &[MeasResult],
) -> Result<(), csv::Error> {
    let mut c = csv::WriterBuilder::new().has_headers(false).from_writer(w);
    if header {
        c.write_record(CSV_HEADER.split(','))?;
    }
    let an = match analysis {
        MeasAnalysis::Tran => "tran",
        MeasAnalysis::Ac => "ac",
        MeasAnalysis::Dc => "dc",
    };
    let num = |v: Option<f64>| v.map(format_number).unwrap_or_default();
    for r in results {
        let mut row = [None; 6];
        let mut err = String::new();
        match &r.outcome {
            Ok(m) => {
                row[0] = Some(m.value());
                match *m {
                    Measured::Interval { trig, targ, .. } => {
                        row[4] = Some(trig);
                        row[5] = Some(targ);
                    }
                    Measured::Find { at, .. } | Measured::Deriv { at, .. } => row[1] = Some(at),
                    Measured::Stat { from, to, at, .. } => {
                        row[1] = at;
                        row[2] = Some(from);
                        row[3] = Some(to);
                    }
                    Measured::When { .. } | Measured::Param { .. } => {}
                }
            }
            Err(e) => err = e.clone(),
        }
        let mut rec = vec![an.to_string(), r.name.clone()];
        rec.extend(row.iter().map(|v| num(*v)));
        rec.push(err);
        c.write_record(&rec)?;
    }
    c.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok(name: &str, m: Measured) -> MeasResult {
        MeasResult {
            name: name.into(),
            outcome: Ok(m),
        }
    }

    /// The lines of ngspice 39's goldens (tests/decks/meas/*.out), character for
    /// character, from the values it printed.
    #[test]
    fn lines_as_ngspice_prints_them() {
        let cases = [
            (
                ok(
                    "trise",
                    Measured::Interval {
                        value: 2.197225e-3,
                        targ: 2.302586e-3,
                        trig: 1.053610e-4,
                    },
                ),
                "trise               =  2.197225e-03 targ=  2.302586e-03 trig=  1.053610e-04",
            ),
            (
                ok(
                    "t_neg",
                    Measured::Interval {
                        value: -3.068523e-4,
                        targ: 6.931477e-4,
                        trig: 1e-3,
                    },
                ),
                "t_neg               =  -3.068523e-04 targ=  6.931477e-04 trig=  1.000000e-03",
            ),
            (
                ok("thalf", Measured::When { at: 6.93148e-4 }),
                "thalf               =   6.93148e-04",
            ),
            (
                ok("tau_est", Measured::Param { value: 1e-3 }),
                "tau_est             =  1.00000e-03",
            ),
            (
                ok(
                    "v_at_tau",
                    Measured::Find {
                        value: 6.321204e-1,
                        at: 1e-3,
                    },
                ),
                "v_at_tau            =  6.321204e-01",
            ),
            (
                ok(
                    "s_avg",
                    Measured::Stat {
                        stat: MeasStat::Avg,
                        value: 0.5,
                        from: 1e-3,
                        to: 3.000008e-3,
                        at: None,
                        with: None,
                    },
                ),
                "s_avg               =  5.000000e-01 from=  1.000000e-03 to=  3.000008e-03",
            ),
            (
                ok(
                    "s_rms",
                    Measured::Stat {
                        stat: MeasStat::Rms,
                        value: 8.66025e-1,
                        from: 1e-3,
                        to: 3e-3,
                        at: None,
                        with: None,
                    },
                ),
                "s_rms               =   8.66025e-01 from=  1.00000e-03 to=  3.00000e-03",
            ),
            (
                ok(
                    "s_min",
                    Measured::Stat {
                        stat: MeasStat::Min,
                        value: -0.5,
                        from: 1e-3,
                        to: 3e-3,
                        at: Some(2.750008e-3),
                        with: None,
                    },
                ),
                "s_min               =  -5.000000e-01 at=  2.750008e-03",
            ),
            (
                ok(
                    "s_integ",
                    Measured::Stat {
                        stat: MeasStat::Integ,
                        value: 2.84155e-4,
                        from: 0.0,
                        to: 2.5e-4,
                        at: None,
                        with: None,
                    },
                ),
                "s_integ             =   2.84155e-04 from=  0.00000e+00 to=  2.50000e-04",
            ),
            (
                ok(
                    "s_pp",
                    Measured::Stat {
                        stat: MeasStat::Pp,
                        value: 2.0,
                        from: 1e-3,
                        to: 3e-3,
                        at: None,
                        with: None,
                    },
                ),
                "s_pp                =  2.000000e+00 from=  1.000000e-03 to=  3.000000e-03",
            ),
            (
                MeasResult {
                    name: "from_param".into(),
                    outcome: Err("x".into()),
                },
                "from_param          =   failed",
            ),
        ];
        for (r, want) in cases {
            assert_eq!(line(&r), want);
        }
        let mut out = Vec::new();
        print(
            &mut out,
            MeasAnalysis::Ac,
            &[ok("f_pk", Measured::When { at: 1e3 })],
        )
        .unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            "\n  Measurements for AC Analysis\n\nf_pk                =   1.00000e+03\n\n"
        );
    }

    #[test]
    fn csv_rows() {
        let rs = [
            ok(
                "trise",
                Measured::Interval {
                    value: 2.0,
                    targ: 3.0,
                    trig: 1.0,
                },
            ),
            ok(
                "s_max",
                Measured::Stat {
                    stat: MeasStat::Max,
                    value: 1.5,
                    from: 0.0,
                    to: 4.0,
                    at: Some(0.25),
                    with: None,
                },
            ),
            MeasResult {
                name: "never".into(),
                outcome: Err("no crossing 1".into()),
            },
        ];
        let mut out = Vec::new();
        write_csv(&mut out, true, MeasAnalysis::Tran, &rs).unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            "analysis,name,value,at,from,to,trig,targ,error\n\
             tran,trise,2e0,,,,1e0,3e0,\n\
             tran,s_max,1.5e0,2.5e-1,0,4e0,,,\n\
             tran,never,,,,,,,no crossing 1\n"
        );
    }
}

//! Netlist reader benchmark (run with `--release`): parse time of large decks.
//!
//! Cases:
//! - `tl082`, `ad633`: the vendors' macromodel files (from `RESONA_VENDOR_MODELS` or
//!   `/work/shared/vendor-models`), read as the body of a deck held in memory;
//! - `vendor60`: the generated 60-cell vendor chain (`resona gen chain --n 60 --d 0.05
//!   --model vendor`), its `.include`s read from the vendor folder;
//! - `synthetic`: 20 000 generated element, model and parameter lines (every element kind,
//!   continuation lines and comments), for throughput.
//!
//! Each case is parsed `--repeat N` times (default 50); the minimum and the median time per
//! parse are printed with the deck's size. On a shared machine the minimum is the figure to
//! compare between builds.
//!
//! Usage: `cargo run --release --example bench_parse -- [--repeat N]`.

use resona::generate::{ChainModel, ChainSpec, chain_netlist};
use resona::netlist::{ParseOptions, parse_bytes, parse_str};
use std::path::PathBuf;
use std::time::{Duration, Instant};

fn vendor_dir() -> PathBuf {
    std::env::var_os("RESONA_VENDOR_MODELS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/work/shared/vendor-models"))
}

fn synthetic(lines: usize) -> String {
    let mut s = String::from("synthetic deck\n.param rbase=1k cbase=10n\n");
    s.push_str(".func sq(x) {x*x}\n.model dx d(is=1e-14 n=1.05 rs=10)\n");
    for i in 0..lines / 10 {
        s.push_str(&format!(
            "r{i} n{i} n{} {{rbase*{}}} tc1=1m\n",
            i + 1,
            i % 7 + 1
        ));
        s.push_str(&format!("c{i} n{i} 0 96.4nF ic=0 ; inline comment\n"));
        s.push_str(&format!("l{i} n{i} m{i} 1u\n"));
        s.push_str(&format!("v{i} m{i} 0 dc 1 ac 1 sin(0 1 1k 0 0 90)\n"));
        s.push_str(&format!("e{i} o{i} 0 poly(2) (n{i},0) (m{i},0) 0 .5 .5\n"));
        s.push_str(&format!("g{i} o{i} 0 value={{v(n{i})*sq(v(m{i}))/10}}\n"));
        s.push_str(&format!("f{i} o{i} 0 v{i} 2\n"));
        s.push_str(&format!("* comment line {i}\nd{i} o{i} n{i} dx 2 off\n"));
        s.push_str(&format!("b{i} q{i} 0 v={{v(o{i}) + 1}}\n"));
        s.push_str(&format!("x{i} n{i} q{i} o{i} amp\n+ gain={{2*rbase}}\n"));
    }
    s.push_str(".subckt amp a b c gain=1\nr1 a b {gain}\n.ends\n.tran 1u 1m\n.end\n");
    s
}

fn time(repeat: usize, mut f: impl FnMut()) -> (Duration, Duration) {
    let mut t: Vec<Duration> = (0..repeat)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed()
        })
        .collect();
    t.sort();
    (t[0], t[t.len() / 2])
}

fn main() {
    let mut repeat = 50;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--repeat" => repeat = args.next().and_then(|v| v.parse().ok()).unwrap_or(50),
            other => {
                eprintln!("unknown argument '{other}'");
                std::process::exit(2);
            }
        }
    }
    let repeat = repeat.max(1);
    let dir = vendor_dir();
    let opts = ParseOptions {
        include_dirs: vec![dir.clone()],
    };
    let mut cases: Vec<(String, Vec<u8>)> = Vec::new();
    for f in ["TL082.mod", "AD633.sub"] {
        match std::fs::read(dir.join(f)) {
            Ok(b) => {
                let mut deck = b"vendor model\n".to_vec();
                deck.extend_from_slice(&b);
                cases.push((f.to_lowercase(), deck));
            }
            Err(e) => eprintln!("{f}: skipped ({e})"),
        }
    }
    let spec = ChainSpec {
        n: 60,
        d: 0.05,
        model: ChainModel::Vendor,
        ..ChainSpec::default()
    };
    let chain = chain_netlist(&spec).expect("chain netlist");
    let synth = synthetic(20_000);
    println!("case        bytes   lines    min ms  median ms   MB/s (min)");
    let report = |name: &str, text: &[u8], f: &mut dyn FnMut()| {
        let (min, med) = time(repeat, f);
        let lines = text.iter().filter(|&&b| b == b'\n').count();
        println!(
            "{name:<10} {:>7} {lines:>7} {:>9.3} {:>10.3} {:>12.1}",
            text.len(),
            min.as_secs_f64() * 1e3,
            med.as_secs_f64() * 1e3,
            text.len() as f64 / min.as_secs_f64() / 1e6
        );
    };
    for (name, deck) in &cases {
        parse_bytes(deck, name, &opts).expect("vendor model parses");
        report(name, deck, &mut || {
            std::hint::black_box(parse_bytes(deck, name, &opts).ok());
        });
    }
    if parse_str(&chain, "vendor60.cir", &opts).is_ok() {
        report("vendor60", chain.as_bytes(), &mut || {
            std::hint::black_box(parse_str(&chain, "vendor60.cir", &opts).ok());
        });
    } else {
        eprintln!(
            "vendor60: skipped (the vendor models are not in {})",
            dir.display()
        );
    }
    parse_str(&synth, "synthetic.cir", &opts).expect("synthetic deck parses");
    report("synthetic", synth.as_bytes(), &mut || {
        std::hint::black_box(parse_str(&synth, "synthetic.cir", &opts).ok());
    });
}

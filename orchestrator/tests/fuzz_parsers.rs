//! Property tests with arbitrary input for the parsers a user feeds: the scenario
//! parser (random TOML and mutations of the real scenarios, then the plan of every run
//! against the test FMU's model description), the modelDescription.xml reader
//! (mutations of the project's and the fixture's files) and the CSV table reader.
//! Each must answer Ok or an error with a message, never panic; what they accept must
//! hold the invariants the master relies on.
//!
//! The generator is seeded, so a run is reproducible; `FUZZ_CASES` (default below, a
//! few seconds each in a debug build) sets the number of inputs per target and
//! `FUZZ_SEED` the seed, for longer runs (`scripts/fuzz-parsers.sh`). A failing input
//! is written to `target/fuzz-failures/`; once fixed, it goes into
//! `tests/fuzz_corpus/<target>/`, which every run replays first.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use fmi2_schema::model_description::ModelDescription;

#[path = "common/fuzz_cases.rs"]
mod fuzz_cases;
use fuzz_cases::{model_description_case, scenario_case, table_case};

/// Inputs per target in CI: about 2 s of CPU each in a debug build (the
/// modelDescription reader parses files of up to 79 variables, so it gets fewer).
const CI_CASES: [(&str, usize); 3] = [
    ("scenario", 1500),
    ("model_description", 400),
    ("table", 1500),
];

fn cases(target: &str) -> usize {
    std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| {
            CI_CASES
                .iter()
                .find(|(t, _)| *t == target)
                .map_or(500, |c| c.1)
        })
}

/// xorshift64*: small, seeded, good enough to pick mutations.
struct Rng(u64);

impl Rng {
    fn new(target: u64) -> Self {
        let seed = std::env::var("FUZZ_SEED")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(0x5eed_0000_0000_0001_u64);
        Rng((seed ^ target.wrapping_mul(0x9e37_79b9_7f4a_7c15)) | 1)
    }
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_owned()
}

/// Tokens spliced into text: syntax, odd numbers, path tricks, long and odd strings.
const TOKENS: &[&str] = &[
    "=",
    "[",
    "]",
    "[[",
    "]]",
    "{",
    "}",
    "\"",
    "'",
    ",",
    ".",
    "\n",
    "#",
    "->",
    "*",
    "nan",
    "-nan",
    "inf",
    "-inf",
    "0",
    "-0.0",
    "1e30",
    "-1e308",
    "1e-320",
    "18446744073709551616",
    "-1",
    "2147483648",
    "true",
    "\"\"",
    "\"../../x\"",
    "\"/\"",
    "\"\\\\\"",
    "\"\\u0000\"",
    "\"${UNSET_VAR}\"",
    "\"${\"",
    "\"a.b -> c.d\"",
    "\"a.*\"",
    "é",
    "\u{feff}",
    "\u{0}",
    "[experiment]",
    "[[run]]",
    "[fmu.a]",
    "[[figure]]",
    "[[run.source]]",
    "[[identification]]",
    "extends = \"scenario.toml\"",
    "extends = \"../x.toml\"",
    "name = \"\"",
    "step = 0.0",
    "stop = 1e30",
    "instances = [\"a\", \"a\"]",
    "kind = \"table\"",
    "kind = \"sine\"",
    "algorithm = \"jacobi\"",
    "order = []",
    "init_max_iterations = 0",
    "<",
    ">",
    "</",
    "/>",
    "<!--",
    "-->",
    "<![CDATA[",
    "&amp;",
    "&#0;",
    "&bogus;",
    "valueReference=\"0\"",
    "causality=\"input\"",
    "causality=\"output\"",
    "index=\"0\"",
    "index=\"99999\"",
    "dependencies=\"1 1 1\"",
    "initial=\"exact\"",
    "declaredType=\"Nope\"",
    "min=\"nan\"",
    "max=\"-inf\"",
    "start=\"\"",
    "<Enumeration/>",
    "<Item name=\"x\" value=\"q\"/>",
];

/// A random mutation of `text`: splice tokens, delete, duplicate or swap lines, truncate.
fn mutate(rng: &mut Rng, text: &str) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for _ in 0..1 + rng.below(4) {
        let n = s.len();
        match rng.below(7) {
            0 | 1 => {
                let at = rng.below(n + 1);
                let tok: Vec<char> = rng.pick(TOKENS).chars().collect();
                s.splice(at..at, tok);
            }
            2 => {
                let at = rng.below(n + 1);
                let len = rng.below(40).min(n - at.min(n));
                s.drain(at..at + len);
            }
            3 => {
                // Replace a value between quotes (TOML strings, XML attributes).
                let quotes: Vec<usize> = (0..n).filter(|&i| s[i] == '"').collect();
                if quotes.len() >= 2 {
                    let k = rng.below(quotes.len() - 1);
                    let (a, b) = (quotes[k] + 1, quotes[k + 1]);
                    let tok: Vec<char> = rng.pick(TOKENS).trim_matches('"').chars().collect();
                    s.splice(a..b, tok);
                }
            }
            4 | 5 => {
                let lines: Vec<String> = s
                    .iter()
                    .collect::<String>()
                    .lines()
                    .map(str::to_owned)
                    .collect();
                if !lines.is_empty() {
                    let (i, j) = (rng.below(lines.len()), rng.below(lines.len()));
                    let mut out = lines.clone();
                    if rng.below(2) == 0 {
                        out.insert(j, lines[i].clone());
                    } else {
                        out.swap(i, j);
                    }
                    s = out.join("\n").chars().collect();
                }
            }
            _ => {
                let at = rng.below(n + 1);
                s.truncate(at);
            }
        }
    }
    s.into_iter().collect()
}

/// Random TOML over the scenario's own keys, with values of random types.
fn random_scenario(rng: &mut Rng) -> String {
    let value = |rng: &mut Rng| -> String {
        match rng.below(9) {
            0 => format!("{}", (rng.next() as i64) >> rng.below(64)),
            // Any f64 bit pattern, in TOML's spelling of NaN.
            1 => format!("{:e}", f64::from_bits(rng.next())).replace("NaN", "nan"),
            2 => format!("{}", rng.below(100) as f64 / 10.0),
            3 => "true".into(),
            4 => format!(
                "\"{}\"",
                rng.pick(&[
                    "a",
                    "a.y",
                    "a.u",
                    "r",
                    "",
                    "../x",
                    "a.y -> a.u",
                    "t.csv",
                    "jacobi",
                    "table",
                    "sine",
                    "constant"
                ])
            ),
            5 => "[\"a\", \"a\"]".into(),
            6 => "{ gain = 2.0, x = 1.5 }".into(),
            7 => "[1.0, nan]".into(),
            _ => rng.pick(TOKENS).to_string(),
        }
    };
    let keys: &[(&str, &[&str])] = &[
        (
            "[experiment]",
            &[
                "start",
                "stop",
                "step",
                "tolerance",
                "algorithm",
                "order",
                "init_max_iterations",
                "init_tolerance",
            ],
        ),
        ("[fmu.a]", &["path", "guid", "parameters", "logging"]),
        (
            "[[run]]",
            &[
                "name",
                "instances",
                "parameters",
                "connections",
                "record",
                "use_identified",
            ],
        ),
        (
            "[[run.source]]",
            &[
                "target",
                "kind",
                "value",
                "amplitude",
                "frequency",
                "file",
                "column",
                "interpolation",
            ],
        ),
        (
            "[[run.signal]]",
            &["name", "kind", "value", "amplitudes", "angular_frequencies"],
        ),
        (
            "[[run.metric]]",
            &[
                "name",
                "kind",
                "signal",
                "reference",
                "after",
                "band",
                "percentile",
            ],
        ),
        (
            "[[figure]]",
            &["name", "title", "y_label", "series", "x_range"],
        ),
        (
            "[[identification]]",
            &[
                "name", "run", "model", "angle", "velocity", "torque", "gravity", "after",
            ],
        ),
    ];
    let mut out = String::new();
    for _ in 0..1 + rng.below(8) {
        let (table, fields) = rng.pick(keys);
        out += table;
        out += "\n";
        for _ in 0..rng.below(6) {
            out += &format!("{} = {}\n", rng.pick(fields), value(rng));
        }
    }
    out
}

/// Runs `f` on `input`, failing the test with the input saved if it panics.
fn no_panic(target: &str, case: usize, input: &[u8], f: impl FnOnce()) {
    if catch_unwind(AssertUnwindSafe(f)).is_err() {
        let dir = root().join("../target/fuzz-failures").join(target);
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(format!("case-{case}"));
        std::fs::write(&p, input).unwrap();
        panic!("{target}: input {case} panicked; saved as {}", p.display());
    }
}

/// The corpus of earlier finds for `target` (each must still not panic).
fn corpus(target: &str) -> Vec<Vec<u8>> {
    let dir = root().join("tests/fuzz_corpus").join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|d| d.map(|e| e.unwrap().path()).collect())
        .unwrap_or_default();
    files.sort();
    files.iter().map(|p| std::fs::read(p).unwrap()).collect()
}

fn fixture_md() -> ModelDescription {
    let text = std::fs::read_to_string(root().join("tests/fixtures/testfmu/modelDescription.xml"))
        .unwrap();
    ModelDescription::parse(&text, "fixture").unwrap()
}

#[test]
fn scenario_parser_and_plan_never_panic() {
    let d = tempfile::tempdir().unwrap();
    let md = fixture_md();
    let seeds: Vec<String> = [
        "../scenarios/paper.toml",
        "../scenarios/anatomical.toml",
        "tests/scenarios/om_mass_spring.toml",
    ]
    .iter()
    .map(|p| std::fs::read_to_string(root().join(p)).unwrap())
    .chain(std::iter::once(
        "[experiment]\nstop = 1.0\nstep = 0.1\n[fmu.a]\npath = \"t\"\nparameters = { gain = 2.0 }\n\
         [fmu.b]\npath = \"t\"\n[[run]]\nname = \"r\"\nconnections = [\"a.y -> b.u\"]\nrecord = [\"a.y\", \"b.*\"]\n\
         [[run.source]]\ntarget = \"a.u\"\nkind = \"sine\"\namplitude = 1.0\nfrequency = 2.0\n\
         [[run.metric]]\nname = \"m\"\nkind = \"rms\"\nsignal = \"a.y\"\n"
            .to_owned(),
    ))
    .collect();
    for (k, input) in corpus("scenario").iter().enumerate() {
        let text = String::from_utf8_lossy(input);
        no_panic("scenario-corpus", k, input, || {
            scenario_case(&text, d.path(), &md)
        });
    }
    let mut rng = Rng::new(1);
    let n = cases("scenario");
    for case in 0..n {
        let text = if case % 3 == 2 {
            random_scenario(&mut rng)
        } else {
            let seed = rng.pick(&seeds).clone();
            mutate(&mut rng, &seed)
        };
        no_panic("scenario", case, text.as_bytes(), || {
            scenario_case(&text, d.path(), &md)
        });
    }
    eprintln!("scenario parser and plan: {n} inputs (+ corpus)");
}

#[test]
fn model_description_reader_never_panics() {
    let seeds: Vec<String> = [
        "../modelDescription/arm.xml",
        "../modelDescription/controller.xml",
        "tests/fixtures/testfmu/modelDescription.xml",
    ]
    .iter()
    .map(|p| std::fs::read_to_string(root().join(p)).unwrap())
    .collect();
    for (k, input) in corpus("model_description").iter().enumerate() {
        let text = String::from_utf8_lossy(input);
        no_panic("model_description-corpus", k, input, || {
            model_description_case(&text)
        });
    }
    let mut rng = Rng::new(2);
    let n = cases("model_description");
    for case in 0..n {
        let seed = rng.pick(&seeds).clone();
        let text = mutate(&mut rng, &seed);
        no_panic("model_description", case, text.as_bytes(), || {
            model_description_case(&text)
        });
    }
    eprintln!("modelDescription reader: {n} inputs (+ corpus)");
}

#[test]
fn csv_table_reader_never_panics() {
    let d = tempfile::tempdir().unwrap();
    let path = d.path().join("t.csv");
    let seeds = [
        "time,u,v\n0,1,2\n0.5,2,3\n1,0,-1\n",
        "time , u\n 0 , 1e3\n1e-3, -2\n",
        "time,u\n0,1\n",
        "time,u\n0,nan\n1,2\n",
    ];
    let paper =
        std::fs::read_to_string(root().join("../scenarios/data/paper_excitations.csv")).unwrap();
    let head: String = paper.lines().take(30).map(|l| format!("{l}\n")).collect();
    let seeds: Vec<String> = seeds.iter().map(|s| s.to_string()).chain([head]).collect();
    for (k, input) in corpus("table").iter().enumerate() {
        no_panic("table-corpus", k, input, || table_case(input, &path));
    }
    let mut rng = Rng::new(3);
    let n = cases("table");
    for case in 0..n {
        let seed = rng.pick(&seeds).clone();
        let mut bytes = mutate(&mut rng, &seed).into_bytes();
        if case % 5 == 0 && !bytes.is_empty() {
            // Invalid UTF-8 too.
            let at = rng.below(bytes.len());
            bytes[at] = 0xff;
        }
        no_panic("table", case, &bytes, || table_case(&bytes, &path));
    }
    eprintln!("CSV table reader: {n} inputs (+ corpus)");
}

#!/usr/bin/env bash
# Coverage-guided fuzzing with AFL++ (afl.rs, stable Rust) of the targets in fuzz/:
# the scenario parser and plan, the modelDescription.xml reader, the CSV table reader,
# and the three FMUs' state deserialization and FMI call sequences (in process, so AFL
# sees their coverage). The invariants are those of the seeded property tests CI runs
# (orchestrator/tests/fuzz_parsers.rs, tests/tests/fmi_fuzz.rs).
#
#   scripts/fuzz-afl.sh [SECONDS] [TARGET...]   (default: 60 s each, every target)
#
# Installs cargo-afl if missing (it builds AFL++ once). Seeds come from the project's
# own files; findings land in target/afl/<target>/default/{crashes,hangs}/. A crash of
# a parser target, once fixed, goes into orchestrator/tests/fuzz_corpus/<target>/,
# which the property tests replay on every run. Prints, per target, the inputs run,
# the paths found and the crashes and hangs.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
seconds="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(scenario model_description table fmu_state calls)
if ! command -v cargo-afl >/dev/null 2>&1; then
    cargo install --locked cargo-afl
fi
cargo afl config --build >/dev/null 2>&1 || true # once per toolchain; an error if already built
(cd fuzz && cargo afl build --release --quiet)
bin="$here/fuzz/target/release"
work="$here/target/afl"
mkdir -p "$work"

seed() { # target -> its seed folder
    local t=$1 d="$work/$1/seeds"
    rm -rf "$d"
    mkdir -p "$d"
    case $t in
        scenario)
            cp scenarios/paper.toml scenarios/point_mass.toml orchestrator/tests/scenarios/om_mass_spring.toml "$d/"
            cp orchestrator/tests/fuzz_corpus/scenario/* "$d/" 2>/dev/null || true ;;
        model_description)
            cp modelDescription/controller.xml modelDescription/arm.xml \
                orchestrator/tests/fixtures/testfmu/modelDescription.xml "$d/" 2>/dev/null
            cp orchestrator/tests/fuzz_corpus/model_description/* "$d/" 2>/dev/null || true ;;
        table)
            printf 'time,u,v\n0,1,2\n0.5,2,3\n1,0,-1\n' >"$d/small.csv"
            head -30 scenarios/data/paper_excitations.csv >"$d/paper.csv"
            cp orchestrator/tests/fuzz_corpus/table/* "$d/" 2>/dev/null || true ;;
        fmu_state)
            "$bin/fmu_state" seeds "$d" ;;
        calls)
            # arm, controller, patient: set up, initialize, step, read, save, step, restore
            for m in 0 1 2; do
                printf "\\x0$m\\x00\\x00\\x01\\x00\\x02\\x00\\x03\\x01\\x07\\x00\\x08\\x00\\x03\\x05\\x09\\x00\\x07\\x00" >"$d/init-step-$m"
            done ;;
    esac
    echo "$d"
}

printf '%-18s %10s %8s %8s %8s %8s\n' target inputs execs/s paths crashes hangs
for t in "${targets[@]}"; do
    seeds=$(seed "$t")
    out="$work/$t"
    rm -rf "$out/default"
    # -V: stop after SECONDS; -t: a run over 2 s is a hang; AFL_NO_UI: a log, not a TUI.
    AFL_NO_UI=1 AFL_SKIP_CPUFREQ=1 AFL_I_DONT_CARE_ABOUT_MISSING_CRASHES=1 \
        timeout $((seconds + 120)) cargo afl fuzz -i "$seeds" -o "$out" -V "$seconds" -t 2000 \
        -- "$bin/$t" >"$out.log" 2>&1 || { echo "$t: afl-fuzz failed, see $out.log"; tail -5 "$out.log"; continue; }
    stats="$out/default/fuzzer_stats"
    get() { awk -F' *: *' -v k="$1" '$1 == k { print $2 }' "$stats"; }
    printf '%-18s %10s %8s %8s %8s %8s\n' "$t" "$(get execs_done)" "$(get execs_per_sec)" \
        "$(get corpus_count)" "$(get saved_crashes)" "$(get saved_hangs)"
done
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"

#!/usr/bin/env bash
# Regenerates the regression corpus: one counterexample per planted fault, plus the paper's
# own law started inside one time step of contact (a time-step artefact). Each file is
# replayed by tests/findings/test_corpus.py, which demands its stored margin back exactly.
set -euo pipefail
cd "$(dirname "$0")"
work=$(mktemp -d)
run() {  # NAME ARGS...: fuzz into a scratch folder, keep the first finding as corpus/NAME.json
    local name=$1; shift
    fovca fuzz --max-reports 1 --out "$work/$name" "$@" > /dev/null || true
    cp "$work/$name"/cx-*-0.json "corpus/$name.json"
}
mkdir -p corpus
run printed-eq3 --mutant printed-eq3 --budget 2000
run yaw-gain-pi --mutant yaw-gain-pi --property turn-bound --budget 2000
run yaw-gain-tenth --mutant yaw-gain-tenth --budget 5000
run no-saturation-blind --mutant no-saturation-blind --property blind-approach --budget 2000
run coarse-dt --mutant coarse-dt --min-gap 0.5 --steps 100 --budget 2000
run paper-touching-start --min-gap 0.01 --budget 5000
rm -rf "$work"

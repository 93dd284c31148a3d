#!/usr/bin/env bash
# Builds the unit tests in the instrumented build (build-fuzz/: clang-14, ASan and UBSan, the
# build scripts/fuzz.sh also uses) and runs them with CTest: `ctest -L unit` less the tests
# left out below. A sanitizer report stops the test that made it, which then fails.
# docs/reliability.md ("Unit tests under ASan and UBSan") says what is left out and why;
# docs/benchmarks.md ("Reliability runs: fuzzing, sanitizers, soak and fault grid") has the costs.
# Usage: scripts/sanitize.sh [extra ctest args...]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
jobs="${VANTAGE_JOBS:-$(nproc)}"
bash scripts/configure-instrumented.sh
cmake --build build-fuzz --target vantage_unit_tests -j "$jobs"
# Left out by label: the node and python tests (`peer`, `script`), where no C++ of ours runs
# but the MAVLink codec that its fuzz harness covers.
# Left out by name, to keep the run short (5.5 of its 12.5 min at -j1, under ASan):
#   - the sweeps over many seeds of the world generator, and the Embree ray caster against the
#     reference caster on the shared maps (../shared), each 15 to 75 s here;
#   - the two statistical comparisons of the MPC's solvers against Ceres over 300 random
#     problems: their bounds were set on what GCC draws, and clang draws other problems
#     (arguments such as Eigen::Vector3d(unit(rng), unit(rng), 0.0) are evaluated in another
#     order), on which they fail without any sanitizer report (docs/reliability.md).
excluded=(
  '^WorldGeneratorTest\.(RangesHoldOverManySeeds|EveryCaseIsSaneAndFarFromTheLimits|StartAndPeopleAreClearOfTheMeshAndTheBoxes)$'
  '^Maps/SharedMapTest\.Agrees/'
  '^WorldReferenceCasterTest\.SharedScenariosAgree$'
  '^MpcControllerTest\.StructuredSolver(MatchesCeresAroundPeople|IsNoWorseThanCeresNearWalls)$'
)
exclude_names="$(IFS='|'; echo "${excluded[*]}")"
export UBSAN_OPTIONS="print_stacktrace=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
(cd build-fuzz && ctest --output-on-failure -j "$jobs" -L unit -LE 'peer|script' \
  -E "$exclude_names" "$@")

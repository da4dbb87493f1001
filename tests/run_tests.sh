#!/usr/bin/env bash
# The test suite behind `make test`: pytest over tests/ (kernel unit tests, closed-form single-contact
# and single-bond decks on the built binary, deck smoke tests, validation-loop tests).
# Fails when any test fails AND when no test was collected (pytest exit code 5).
set -uo pipefail
cd "$(dirname "$0")/.."
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# no core binding: Open MPI binds every single-rank run to core 0 otherwise (tools/runner.py)
export OMPI_MCA_hwloc_base_binding_policy=none
mkdir -p build/test-reports
# the full overload matrix is `make test-robustness` (-m overload); it does not fit CI's budget
.venv/bin/python -m pytest -ra --durations=15 --junitxml=build/test-reports/pytest.xml -m "not overload" "$@" tests
rc=$?
if [ $rc -eq 5 ]; then
  echo "run_tests: ERROR: pytest collected no tests" >&2
  exit 1
fi
exit $rc

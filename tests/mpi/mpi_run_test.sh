#!/bin/sh
# The MPI runs of the heavy commands against the one-process run (docs/mpi.md), on loopback.
#   mpi_run_test.sh APPFAB MPIEXEC MODE [NP]
#   MODE mc NP         optics mc on NP processes (1 thread each) writes the same bytes as one process
#   MODE mc-threads NP optics mc on NP processes of 2 threads each, the same bytes again
#   MODE table NP      optics table build on NP processes, the same bytes as one process
#   MODE study NP      bench validate (2 targets, 10^4 photons, no local method) on NP processes: the same plot bytes
#                      and the same result tables (fit_validation.md less its timing lines)
#   MODE resume        a table build killed after 5 rows leaves its checkpoint and no table; the rerun
#                      on 2 processes resumes it and writes the same bytes; a checkpoint of another
#                      index is refused, naming the field
#   MODE dead-rank     rank 1 of 2 dies after 2 blocks (APPFAB_TEST_ABORT_*): the job fails, no output
# Small problems, so each case takes seconds. Exits non-zero with a message on the first mismatch.
set -u
appfab=$1 mpiexec=$2 mode=$3 np=${4:-2}
work=$(mktemp -d "${TMPDIR:-/tmp}/appfab-mpi-test.XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
mpi() { n=$1; shift; "$mpiexec" --oversubscribe -np "$n" "$appfab" "$@" --mpi; }
mc_args="-q optics mc --albedo 0.95 --g 0.3 --optical-thickness 4 --photons 120000 --r-bins 16 --seed 7"
table_args="-q optics table build --eta 1.47 --u-step 0.5 --v-step 0.5 --quadrature-points 8"
mkdir -p "$work/one" "$work/mpi"
case $mode in
  mc | mc-threads)
    threads=1
    [ "$mode" = mc-threads ] && threads=2
    $appfab $mc_args --threads 1 --out "$work/one/mc.json" > /dev/null || fail "one-process optics mc"
    mpi "$np" $mc_args --threads $threads --out "$work/mpi/mc.json" > /dev/null || fail "optics mc on $np processes"
    cmp "$work/one/mc.json" "$work/mpi/mc.json" || fail "optics mc: $np processes x $threads threads differ from one process"
    ;;
  table)
    $appfab $table_args --threads 1 --out "$work/one/t.json" 2> /dev/null || fail "one-process table build"
    mpi "$np" $table_args --threads 1 --out "$work/mpi/t.json" 2> /dev/null || fail "table build on $np processes"
    cmp "$work/one/t.json" "$work/mpi/t.json" || fail "table build: $np processes differ from one process"
    ;;
  study)
    study_args="-q bench validate --targets 2 --photons 10000 --no-local --seed 5 --threads 1"
    $appfab $study_args --out "$work/one/study" > /dev/null 2>&1 || fail "one-process bench validate"
    mpi "$np" $study_args --out "$work/mpi/study" > /dev/null 2> "$work/err.txt" ||
      fail "bench validate on $np processes: $(cat "$work/err.txt")"
    cmp "$work/one/study/fit_validation.svg" "$work/mpi/study/fit_validation.svg" ||
      fail "bench validate: the plot on $np processes differs"
    # The results: the method table less its two timing columns, the per-target and pigment tables.
    for d in one mpi; do
      sed -n '/^| method/,/^$/p' "$work/$d/study/fit_validation.md" | cut -d'|' -f1-7 > "$work/$d/methods.txt"
      sed -n '/^## Per target/,$p' "$work/$d/study/fit_validation.md" > "$work/$d/tables.txt"
    done
    [ -s "$work/one/methods.txt" ] && [ -s "$work/one/tables.txt" ] || fail "no result tables in fit_validation.md"
    cmp "$work/one/methods.txt" "$work/mpi/methods.txt" || fail "bench validate: method table differs"
    cmp "$work/one/tables.txt" "$work/mpi/tables.txt" || fail "bench validate: result tables differ"
    ;;
  resume)
    $appfab $table_args --threads 1 --out "$work/one/t.json" 2> /dev/null || fail "one-process table build"
    APPFAB_TEST_ABORT_AFTER_BLOCKS=5 $appfab $table_args --threads 1 --out "$work/mpi/t.json" \
      --checkpoint "$work/mpi/ck.json" 2> "$work/err.txt" && fail "the killed build succeeded"
    grep -q "dies after 5 blocks" "$work/err.txt" || fail "the abort hook did not fire: $(cat "$work/err.txt")"
    [ -e "$work/mpi/t.json" ] && fail "a killed build left a table"
    [ -s "$work/mpi/ck.json" ] || fail "a killed build left no checkpoint"
    grep -q '"appfab.rho_table_checkpoint"' "$work/mpi/ck.json" || fail "the checkpoint has no format"
    $appfab -q optics table build --eta 1.41 --u-step 0.5 --v-step 0.5 --quadrature-points 8 \
      --out "$work/mpi/t.json" --checkpoint "$work/mpi/ck.json" 2> "$work/err.txt" && fail "another index resumed"
    grep -q "spec.eta: 1.47 differs from this build's 1.41" "$work/err.txt" || fail "wrong message: $(cat "$work/err.txt")"
    mpi 2 $table_args --threads 1 --out "$work/mpi/t.json" --checkpoint "$work/mpi/ck.json" 2> /dev/null ||
      fail "the resumed build on 2 processes"
    cmp "$work/one/t.json" "$work/mpi/t.json" || fail "the resumed table differs from the uninterrupted one"
    [ -e "$work/mpi/ck.json" ] && fail "the checkpoint was not removed after the table was written"
    ;;
  dead-rank)
    APPFAB_TEST_ABORT_AFTER_BLOCKS=2 APPFAB_TEST_ABORT_RANK=1 mpi 2 $mc_args --threads 1 \
      --out "$work/mpi/mc.json" > /dev/null 2> "$work/err.txt" && fail "a job with a dead rank succeeded"
    grep -q "process of rank 1 dies after 2 blocks" "$work/err.txt" || fail "rank 1 did not die: $(cat "$work/err.txt")"
    grep -q "rank 1" "$work/err.txt" || fail "no message names the dead rank"
    [ -e "$work/mpi/mc.json" ] && fail "a failed job left its output"
    ls "$work/mpi" | grep -q . && fail "a failed job left files: $(ls "$work/mpi")"
    ;;
  *) fail "unknown mode $mode" ;;
esac
echo "ok: $mode $np"

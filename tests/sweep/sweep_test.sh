#!/usr/bin/env bash
# The sweep on the real experiment programs, at a budget of seconds per cell
# (examples/reproduce_tests.cmake registers each mode as a test):
#   sweep_test.sh reference  BIN WORK          the grid with --jobs 1: the reference run directories
#   sweep_test.sh jobs       BIN WORK N        the grid with --jobs N: the same bytes as the reference
#   sweep_test.sh mpi        BIN WORK MPIEXEC  reproduce_mpi under mpirun -np 2: the same bytes
#   sweep_test.sh slurm      BIN WORK          an array task (--cell slurm, SLURM_ARRAY_TASK_ID=2)
#   sweep_test.sh add_method BIN WORK          a baseline added to a finished sweep: the same bytes
#   sweep_test.sh kill       BIN WORK          SIGKILL to the sweep's process group while a cell is
#                                              part-way, then the same command again: the same bytes
# Each prints its wall time; a failure says which file differs.
set -euo pipefail
mode=$1 bin=$2 work=$3
grid=(--worlds block_stacking --seeds 1-4 --scale 0.02 --episodes 2)
ref=$work/reference

# Every cell's results, curves and tables equal the reference's, and the run directories hold no
# wall-clock time outside times.json.
same_as_reference() {
  local root=$1 n=0
  for f in $(cd "$ref" && find . -name results.json -o -name results.md -o -name curves.csv | sort); do
    cmp "$ref/$f" "$root/$f" || { echo "differs from the reference: $root/$f"; exit 1; }
    n=$((n + 1))
  done
  [ "$n" -eq 12 ] || { echo "expected 12 files (4 cells x 3), compared $n"; exit 1; }
  if grep -l seconds $(find "$root" -name results.json); then echo "a wall-clock time in results.json"; exit 1; fi
  [ "$(find "$root" -name times.json | wc -l)" -eq 4 ] || { echo "times.json missing in a cell"; exit 1; }
  echo "4 cells, the same bytes as the reference"
}

timed() {
  local t0 t1
  t0=$(date +%s%N)
  "$@"
  t1=$(date +%s%N)
  echo "wall: $(( (t1 - t0) / 1000000 )) ms for: $*"
}

case $mode in
  reference)
    rm -rf "$ref"
    timed "$bin/reproduce" "${grid[@]}" --jobs 1 --out "$ref"
    # A second run finds every cell finished and runs nothing.
    "$bin/reproduce" "${grid[@]}" --jobs 1 --out "$ref" | grep -q "0 run, 4 already finished" ||
      { echo "a finished sweep ran cells again"; exit 1; }
    ;;
  jobs)
    root=$work/jobs-$4
    rm -rf "$root"
    timed "$bin/reproduce" "${grid[@]}" --jobs "$4" --out "$root"
    same_as_reference "$root"
    ;;
  mpi)
    # Containers often forbid the cross-process memory copy Open MPI's shared-memory transport
    # tries first; the ranks exchange a few bytes, so it is not needed.
    export OMPI_MCA_btl_vader_single_copy_mechanism=none
    root=$work/mpi
    rm -rf "$root"
    timed "$4" --allow-run-as-root --oversubscribe -np 2 "$bin/reproduce_mpi" "${grid[@]}" --out "$root" > "$work/mpi.log"
    cat "$work/mpi.log"
    # Both ranks ran cells, and rank 0 printed the gathered summary of all four.
    grep -q "^\[rank 0\] cell 0 " "$work/mpi.log" && grep -q "^\[rank 1\] cell 1 " "$work/mpi.log" ||
      { echo "the cells were not shared between the ranks"; exit 1; }
    grep -q "^sweep: 4 cells, 4 run" "$work/mpi.log" || { echo "no gathered summary"; exit 1; }
    same_as_reference "$root"
    ;;
  kill)
    root=$work/killed
    rm -rf "$root"
    # Its own process group, so that the kill takes the sweep and its children together.
    setsid "$bin/reproduce" "${grid[@]}" --jobs 1 --out "$root" > "$work/killed.log" 2>&1 &
    pid=$!
    # Wait for a cell past its first checkpoint and not yet finished, with one finished before it.
    for _ in $(seq 1 2000); do
      if [ -e "$root/block_stacking/scale-0.02_episodes-2/seed-0001/results.json" ] &&
         [ -e "$root/block_stacking/scale-0.02_episodes-2/seed-0002/block_stacking.ckpt" ] &&
         [ ! -e "$root/block_stacking/scale-0.02_episodes-2/seed-0002/results.json" ]; then
        break
      fi
      sleep 0.01
    done
    kill -KILL -- "-$pid" 2>/dev/null || { echo "the sweep ended before it could be killed"; exit 1; }
    wait "$pid" 2>/dev/null || true
    [ ! -e "$root/block_stacking/scale-0.02_episodes-2/seed-0002/results.json" ] ||
      { echo "killed too late: cell 1 had finished"; exit 1; }
    timed "$bin/reproduce" "${grid[@]}" --jobs 1 --out "$root" | tee "$work/resumed.log"
    grep -q "cell 0 .*: " "$work/resumed.log" && { echo "the finished cell 0 was run again"; exit 1; }
    grep -q "cell 1 .*started (partial)" "$work/resumed.log" || { echo "cell 1 was not resumed"; exit 1; }
    grep -q "resumed from" "$root/block_stacking/scale-0.02_episodes-2/seed-0002/log.txt" ||
      { echo "cell 1 started over instead of resuming from its checkpoint"; exit 1; }
    same_as_reference "$root"
    ;;
  slurm)
    # An array task: the cell SLURM_ARRAY_TASK_ID names, and only that one.
    root=$work/slurm
    rm -rf "$root"
    export SLURM_ARRAY_TASK_ID=2
    timed "$bin/reproduce" "${grid[@]}" --cell slurm --out "$root" | tee "$work/slurm.log"
    grep -q "^sweep: 1 of 4 cells, 1 run" "$work/slurm.log" || { echo "not one cell of four"; exit 1; }
    [ "$(find "$root" -name results.json | wc -l)" -eq 1 ] || { echo "more than the one cell ran"; exit 1; }
    for f in results.json results.md curves.csv; do
      cmp "$ref/block_stacking/scale-0.02_episodes-2/seed-0003/$f" "$root/block_stacking/scale-0.02_episodes-2/seed-0003/$f" ||
        { echo "cell 2's $f differs from the reference"; exit 1; }
    done
    echo "cell 2 alone, the same bytes as the reference"
    ;;
  add_method)
    # A baseline added to a finished sweep: the cells resume (stages 1-4 from their checkpoints)
    # and end with the same bytes as a sweep that asked for it from the start. Then a grid that
    # does not name the baseline but adds a lambda keeps the baseline's column.
    two=(--worlds block_stacking --seeds 1-2 --scale 0.02 --episodes 2 --jobs 2)
    later=$work/added_later from_start=$work/from_start
    rm -rf "$later" "$from_start"
    "$bin/reproduce" "${two[@]}" --out "$later" > /dev/null
    timed "$bin/reproduce" "${two[@]}" --methods vice,lirf,lirf_verify,gt_state --out "$later" | tee "$work/added.log"
    [ "$(grep -c 'started (partial)' "$work/added.log")" -eq 2 ] || { echo "the finished cells were not resumed"; exit 1; }
    "$bin/reproduce" "${two[@]}" --methods vice,lirf,lirf_verify,gt_state --out "$from_start" > /dev/null
    for f in $(cd "$from_start" && find . -name results.json -o -name results.md -o -name curves.csv | sort); do
      cmp "$from_start/$f" "$later/$f" || { echo "a baseline added later differs: $f"; exit 1; }
    done
    "$bin/reproduce" "${two[@]}" --ablate-lambda 100 --out "$later" > /dev/null
    for f in $(find "$later" -name results.json); do
      grep -q '"gt_state": null' "$f" && { echo "the gt_state column was lost: $f"; exit 1; }
      grep -q '"lambda": 100' "$f" || { echo "no lambda 100 row: $f"; exit 1; }
    done
    echo "a baseline added later: the same bytes; a later grid kept its column"
    ;;
  *) echo "unknown mode $mode"; exit 2 ;;
esac

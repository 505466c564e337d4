# usage: bash benchmarks/gpu_solver_tolerance.sh [LANES] [CREATURE]  (device machine; carry [".whl"])
# The env step with MJX's Newton solver allowed to stop early: the shipped tolerance 1e-8 against
# tolerance 1e-6 and 1e-4, in one call (physics.py rows; ~200 s). Defaults: LANES 15,105,
# CREATURE daisy4. Brings back $OUT/tolerance.log and the RESULTS.md sections it appended
# ($OUT/RESULTS_tolerance.md). Predictions and result: NOTES.md ("The solver's tolerance";
# session 30 on an H100: 1.05x at B = 15, 1.03x at B = 105, against 1.3-1.8x on the CPU).
source benchmarks/gpu_setup.sh || exit 1
E=${1:-15,105}; C=${2:-daisy4}
{
  $PY benchmarks/physics.py --creatures $C --batch $E --steps 40 --reps 3 --skip-raw --mjc-steps 2000
  $PY benchmarks/physics.py --creatures $C --batch $E --steps 40 --reps 3 --skip-raw --mjc-steps 2000 --opt tolerance=1e-6
  $PY benchmarks/physics.py --creatures $C --batch $E --steps 40 --reps 3 --skip-raw --mjc-steps 2000 --opt tolerance=1e-4
} 2>&1 | tee $OUT/tolerance.log
diff /tmp/RESULTS.before benchmarks/RESULTS.md | sed -n 's/^> //p' > $OUT/RESULTS_tolerance.md

# usage: bash benchmarks/gpu_physics_variants.sh  (device machine, after the wheels are installed)
# The NOTES.md predictions, one physics.py run each on daisy4 at B = 1 and 105, baseline first in
# the same call. Brings back one log per variant and benchmarks/RESULTS.md.
for v in "" "--substeps 5" "--opt ls_iterations=4"; do
  n=$(echo "base$v" | tr -c 'a-zA-Z0-9' '_')
  ( timeout 90 python3 benchmarks/physics.py --creatures daisy4 --batch 1,105 --steps 40 --reps 3 --skip-raw --mjc-steps 2000 $v ) > $OUT/phys_$n.log 2>&1
  tail -6 $OUT/phys_$n.log
done
cp benchmarks/RESULTS.md $OUT/

# usage: bash benchmarks/gpu_run_out.sh NAME K  (device machine, after gpu_train.sh NAME ...)
# Brings a training workdir (/tmp/runs/NAME: checkpoints with the replay, config, records) back
# to the CPU machine so that a later device session can resume it (benchmarks/run_stage.sh
# then benchmarks/gpu_run_in.sh). A call brings back at most 64 MiB in files of at most 16 MiB,
# so on the first call (K = 0) this packs the workdir once into /tmp/runout/NAME.tar.gz, splits
# it into 15 MiB parts and writes their SHA-256 (NAME.sha256, and the whole file's in
# NAME.tar.sha256); call K copies parts 4K .. 4K+3 and both sums to $OUT. It says how many
# calls the rest needs. Fetch every call's files (the run tool copies them to files_at).
# RUNS (default /tmp/runs), PACK (default /tmp/runout) and PART (default 15M) are settable for
# tests.
set -eo pipefail
NAME=$1 K=${2:-0} RUNS=${RUNS:-/tmp/runs} PACK=${PACK:-/tmp/runout}
[ -d "$RUNS/$NAME" ] || { echo "gpu_run_out: no workdir $RUNS/$NAME" >&2; exit 1; }
P=$PACK/$NAME
if [ "$K" = 0 ] || [ ! -f "$P/$NAME.sha256" ]; then
  rm -rf "$P" && mkdir -p "$P"
  tar -cf - -C "$RUNS" "$NAME" | gzip -1 > "$P/$NAME.tar.gz"  # raw .npy replay rows: ~1.6x (session 40)
  (cd "$P" && sha256sum "$NAME.tar.gz" > "$NAME.tar.sha256" \
    && split -b "${PART:-15M}" -d -a 3 "$NAME.tar.gz" "$NAME.part_" && rm "$NAME.tar.gz" \
    && sha256sum "$NAME".part_* > "$NAME.sha256")
fi
mapfile -t PARTS < <(cd "$P" && ls "$NAME".part_* | sort)
N=${#PARTS[@]} CALLS=$(( (${#PARTS[@]} + 3) / 4 ))
cp "$P/$NAME.sha256" "$P/$NAME.tar.sha256" "$OUT/"
for i in $(seq $(( 4 * K )) $(( 4 * K + 3 ))); do
  [ "$i" -lt "$N" ] && cp "$P/${PARTS[$i]}" "$OUT/"
done
echo "gpu_run_out: $NAME in $N parts of 15 MiB, $CALLS calls (K = 0 .. $(( CALLS - 1 ))); this was K = $K"

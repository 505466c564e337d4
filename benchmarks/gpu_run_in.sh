# usage: bash benchmarks/gpu_run_in.sh PIECE_DIR NAME  (device machine; carry [PIECE_DIR])
# One carry piece of a workdir staged by benchmarks/run_stage.sh (.runs/NAME/inI). Copies it to
# /tmp/runin/NAME; once all pieces are there (COUNT), checks the archive's SHA-256 and unpacks it
# into /tmp/runs/NAME (replacing what was there), where gpu_train.sh NAME resumes it.
# RUNS (default /tmp/runs) and STAGE (default /tmp/runin) are settable for tests.
set -e
NAME=$2 RUNS=${RUNS:-/tmp/runs} S=${STAGE:-/tmp/runin}/$2
mkdir -p "$S" && cp "$1"/piece_* "$1/$NAME.tar.sha256" "$1/COUNT" "$S/"
have=$(ls "$S"/piece_* | wc -l) want=$(cat "$S/COUNT")
if [ "$have" -lt "$want" ]; then echo "gpu_run_in: $NAME: $have of $want pieces"; exit 0; fi
cd "$S" && cat piece_* > "$NAME.tar.gz" && sha256sum -c --quiet "$NAME.tar.sha256"
mkdir -p "$RUNS" && rm -rf "${RUNS:?}/$NAME" && tar -xzf "$NAME.tar.gz" -C "$RUNS" && rm -f "$NAME.tar.gz" piece_*
echo "gpu_run_in: $NAME unpacked into $RUNS/$NAME ($want pieces, SHA-256 checked)"

# usage: bash benchmarks/run_stage.sh NAME DIR [DIR ...]  (here, on the CPU machine)
# Collects the parts that gpu_run_out.sh NAME K brought back (the run tool's files_at folders,
# DIR ...) into .runs/NAME/parts/, checks every part's and the whole archive's SHA-256, and
# splits the archive into carry pieces of at most 26 MB (PIECE bytes, settable for tests): .runs/NAME/in1, in2, ... (git-ignored),
# one per device call: a call carries at most 64 MiB with the ~35 MB tracked tree. Then, on one
# warm machine, `bash benchmarks/gpu_run_in.sh .runs/NAME/inI NAME` with carry
# [".runs/NAME/inI"] for every I, and gpu_train.sh NAME resumes the run.
set -e
NAME=$1; shift
R=.runs/$NAME && rm -rf "$R" && mkdir -p "$R/parts"
for d in "$@"; do cp "$d"/"$NAME".* "$R/parts/"; done
cd "$R/parts" && sha256sum -c --quiet "$NAME.sha256"
cat "$NAME".part_* > ../"$NAME.tar.gz" && cd .. && cp "parts/$NAME.tar.sha256" . && sha256sum -c --quiet "$NAME.tar.sha256"
split -b "${PIECE:-26000000}" -d -a 2 "$NAME.tar.gz" piece_
mapfile -t PIECES < <(ls piece_* | sort)
n=${#PIECES[@]}
for i in $(seq 1 "$n"); do
  mkdir -p "in$i" && mv "${PIECES[$((i - 1))]}" "in$i/" && cp "$NAME.tar.sha256" "in$i/" && echo "$n" > "in$i/COUNT"
done
rm -rf parts "$NAME.tar.gz" "$NAME.tar.sha256"
echo "run_stage: $NAME in $n carry pieces: $(ls -d in* | tr '\n' ' ')"

# usage: bash benchmarks/warp_pack.sh  (here, from the project root; needs ~700 MB in /tmp)
# Packs warp-lang 1.18.0's GPU part into three git-ignored folders .wp1, .wp2, .wp3 (~27.5 MB each)
# for `benchmarks/gpu_warp_stage.sh` on the device machine (see there why). Three, not two: a call's
# working tree (tracked files, ~30 MB by session 34, plus what it carries) must stay under 64 MiB.
set -e
ROOT=$PWD W=/tmp/warp_pack && rm -rf $W && mkdir -p $W/x && cd $W
python3 -m pip download -q --no-deps --only-binary=:all: --python-version 3.12 \
  --implementation cp --platform manylinux_2_28_x86_64 -d . warp-lang==1.18.0
cd x && unzip -q ../warp_lang-1.18.0-*.whl && rm -rf warp/examples warp/tests warp/bin/warp-clang.so
xz -6 -T0 -c warp/bin/warp.so > ../warp.so.xz && rm warp/bin/warp.so
tar -cJf ../rest.tar.xz warp warp_lang-1.18.0.dist-info && cd ..
sha256sum warp.so.xz rest.tar.xz > SHA256 && tar -cf wpack.tar warp.so.xz rest.tar.xz SHA256
split -n 3 -d wpack.tar part_ && cd "$ROOT"
for i in 1 2 3; do grep -qx "/.wp$i/" .git/info/exclude || echo "/.wp$i/" >> .git/info/exclude; done
rm -rf .wp1 .wp2 .wp3 && mkdir .wp1 .wp2 .wp3
mv $W/part_00 .wp1/ && mv $W/part_01 .wp2/ && mv $W/part_02 .wp3/ && ls -la .wp1 .wp2 .wp3

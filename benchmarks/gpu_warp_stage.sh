# usage: bash benchmarks/gpu_warp_stage.sh PART_DIR  (device machine)
# NVIDIA Warp (warp-lang 1.18.0, the version mujoco-mjx 3.17 asks for) is a 149 MB wheel, over
# the 64 MiB a device call can carry. Its GPU part travels in three calls on one warm machine, each
# carrying one git-ignored folder made here by `bash benchmarks/warp_pack.sh` (.wp1-.wp3). This
# copies PART_DIR's part to /tmp/wpk; once all three are there it checks their SHA-256 and unpacks
# warp into /tmp/site-warp (add it to PYTHONPATH). warp-clang.so (Warp's CPU back end), its
# examples and tests are left out: the GPU needs none of them.
set -e
mkdir -p /tmp/wpk && cp "$1"/part_* /tmp/wpk/
ls -la /tmp/wpk
if [ -f /tmp/wpk/part_00 ] && [ -f /tmp/wpk/part_01 ] && [ -f /tmp/wpk/part_02 ] && [ ! -d /tmp/site-warp/warp ]; then
  cd /tmp/wpk && cat part_00 part_01 part_02 > wpack.tar && tar -xf wpack.tar && sha256sum -c SHA256
  mkdir -p /tmp/site-warp && tar -xJf rest.tar.xz -C /tmp/site-warp
  xz -dc warp.so.xz > /tmp/site-warp/warp/bin/warp.so && ls -la /tmp/site-warp/warp/bin
fi

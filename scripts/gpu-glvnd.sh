#!/usr/bin/env bash
# Adds glvnd's dispatch libraries (libEGL, libGLdispatch) to ./.gpu/ (after ../shared/tools/gpu-pack.sh, which
# recreates .gpu/): the lent NVIDIA machines have NVIDIA's vendor libraries but not glvnd's, and without them the
# Vulkan ICD (libGLX_nvidia.so.0) fails vkCreateInstance with VK_ERROR_INCOMPATIBLE_DRIVER ("Could not get
# 'vkCreateInstance' via 'vk_icdGetInstanceProcAddr'"); libGLdispatch alone was not enough. With them Dawn finds the
# GPU on Vulkan, and on OpenGL / OpenGL ES through EGL too. On the GPU machine:
#   source .gpu/enter.sh && source .gpu/glvnd.sh && ...
set -eu
[ -d .gpu ] || { echo "gpu-glvnd: run ../shared/tools/gpu-pack.sh first" >&2; exit 1; }
rm -rf .gpu/glvnd && mkdir -p .gpu/glvnd
( cd .gpu/glvnd && apt-get download libglvnd0 libegl1 >/dev/null 2>&1 ) || { apt-get update -qq >/dev/null 2>&1; ( cd .gpu/glvnd && apt-get download libglvnd0 libegl1 >/dev/null ); }
cat > .gpu/glvnd.sh <<'EOS'
for f in .gpu/glvnd/*.deb; do dpkg -x "$f" /opt/glvnd; done
# Dawn's GL backends open the unversioned name.
ln -sf libEGL.so.1 /opt/glvnd/usr/lib/x86_64-linux-gnu/libEGL.so
export LD_LIBRARY_PATH=/opt/glvnd/usr/lib/x86_64-linux-gnu:${LD_LIBRARY_PATH:-}
export __EGL_VENDOR_LIBRARY_DIRS=/usr/share/glvnd/egl_vendor.d
EOS
ls .gpu/glvnd

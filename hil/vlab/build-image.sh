#!/usr/bin/env bash
# Builds the virtual USB lab's boot image: a Debian kernel (PVH vmlinux) and a busybox initramfs
# holding the lab's kernel modules, our programs with their shared libraries, the scenarios and
# the guest init. Debian packages are fetched with `apt-get download` and unpacked with
# `dpkg-deb -x` into the cache: never installed on the host.
#
# Usage: build-image.sh --cache DIR --out DIR --programs "path ..." [--data "path ..."] [--scenarios DIR]
#   --cache      where debs and the unpacked kernel live (kept between runs)
#   --out        receives vmlinux and initramfs.img
#   --programs   host executables copied to /bin in the guest (ldd decides the libraries)
#   --data       files copied to /data in the guest (programs, reference images, ...)
#   --scenarios  folder of *.sh scenarios (default: the scenarios/ folder beside this script)
# Environment: APPFAB_VLAB_KERNEL=<package> picks the kernel package (default: what
# linux-image-amd64 depends on). Exits non-zero with a message naming the missing tool or file.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cache="" out="" programs="" data="" scenarios="$here/scenarios"
while [ $# -gt 0 ]; do
  case "$1" in
    --cache) cache="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --programs) programs="$2"; shift 2 ;;
    --data) data="$2"; shift 2 ;;
    --scenarios) scenarios="$2"; shift 2 ;;
    *) echo "build-image: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[ -n "$cache" ] && [ -n "$out" ] || { echo "build-image: --cache and --out are required" >&2; exit 2; }
for tool in apt-get dpkg-deb cpio gzip xz depmod modprobe ldd; do
  command -v "$tool" >/dev/null || { echo "build-image: '$tool' not found (install kmod, cpio, xz-utils)" >&2; exit 1; }
done
mkdir -p "$cache/debs" "$out"
cache="$(cd "$cache" && pwd)"
out="$(cd "$out" && pwd)"

# 1. Kernel and busybox packages (downloaded once).
kpkg_name="${APPFAB_VLAB_KERNEL:-}"
if [ -z "$kpkg_name" ]; then
  if ls "$cache"/debs/linux-image-*-amd64_*.deb >/dev/null 2>&1; then
    kpkg_name="$(basename "$(ls "$cache"/debs/linux-image-*-amd64_*.deb | sort -V | tail -1)" | cut -d_ -f1)"
  else
    kpkg_name="$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/ {print $2; exit}')"
  fi
fi
[ -n "$kpkg_name" ] || { echo "build-image: cannot resolve the kernel package (apt-cache depends linux-image-amd64)" >&2; exit 1; }
kver="${kpkg_name#linux-image-}"
fetch() {  # fetch <package>: download its .deb into the cache unless one is there
  if ! ls "$cache/debs/$1"_*.deb >/dev/null 2>&1; then
    echo "build-image: apt-get download $1"
    (cd "$cache/debs" && apt-get download -q "$1") || { echo "build-image: apt-get download $1 failed" >&2; exit 1; }
  fi
}
fetch "$kpkg_name"
fetch busybox-static
if [ ! -f "$cache/kpkg/.unpacked-$kver" ]; then
  echo "build-image: unpacking $kpkg_name"
  rm -rf "$cache/kpkg"
  mkdir -p "$cache/kpkg"
  dpkg-deb -x "$(ls "$cache/debs/$kpkg_name"_*.deb | head -1)" "$cache/kpkg"
  depmod -b "$cache/kpkg" "$kver"  # the package ships no modules.dep (its postinst makes it)
  touch "$cache/kpkg/.unpacked-$kver"
fi
if [ ! -x "$cache/busybox/bin/busybox" ]; then
  rm -rf "$cache/busybox"
  dpkg-deb -x "$(ls "$cache"/debs/busybox-static_*.deb | head -1)" "$cache/busybox"
fi

# 2. vmlinux for PVH direct boot (pitfall 2): the bzImage carries an xz-compressed ELF.
if [ ! -s "$cache/vmlinux-$kver" ]; then
  bz="$cache/kpkg/boot/vmlinuz-$kver"
  for off in $(LC_ALL=C grep -obUaP '\xfd7zXZ\x00' "$bz" | cut -d: -f1); do
    tail -c +"$((off + 1))" "$bz" | xz -dc 2>/dev/null > "$cache/vmlinux.tmp" || true
    if [ "$(head -c 4 "$cache/vmlinux.tmp" | od -An -tx1 | tr -d ' ')" = "7f454c46" ]; then
      mv "$cache/vmlinux.tmp" "$cache/vmlinux-$kver"
      break
    fi
  done
  rm -f "$cache/vmlinux.tmp"
  [ -s "$cache/vmlinux-$kver" ] || { echo "build-image: no ELF kernel found inside $bz" >&2; exit 1; }
fi
cp "$cache/vmlinux-$kver" "$out/vmlinux"

# 3. Root file system.
root="$out/rootfs"
rm -rf "$root"
mkdir -p "$root"/{bin,sbin,etc,proc,sys,dev,tmp,run,share,scenarios,lib/modules/"$kver"}
cp "$cache/busybox/bin/busybox" "$root/bin/busybox"
for applet in $("$root/bin/busybox" --list); do
  [ -e "$root/bin/$applet" ] || ln -s busybox "$root/bin/$applet"
done

# Modules with their dependencies, in load order.
kmod_root="$cache/kpkg"
: > "$root/etc/modules.load"
grep -v -E '^\s*(#|$)' "$here/modules.txt" | while read -r m params; do
  modprobe -S "$kver" -d "$kmod_root" --show-depends "$m" | while read -r kind path _; do
    [ "$kind" = "insmod" ] || continue
    rel="${path#"$kmod_root"/}"
    mkdir -p "$root/$(dirname "$rel")"
    cp -n "$path" "$root/$rel"
  done
  echo "$m $params" >> "$root/etc/modules.load"
done
cp "$kmod_root/lib/modules/$kver"/modules.{order,builtin,builtin.modinfo} "$root/lib/modules/$kver/" 2>/dev/null || true
depmod -b "$root" "$kver"

# Programs and their shared libraries (paths kept so ld.so finds them).
copy_with_libs() {
  cp "$1" "$root/bin/"
  ldd "$1" 2>/dev/null | grep -oE '/[^ ]+' | while read -r lib; do
    [ -f "$lib" ] || continue
    mkdir -p "$root/$(dirname "$lib")"
    cp -nL "$lib" "$root/$lib"
  done
}
for p in $programs; do
  [ -x "$p" ] || { echo "build-image: program '$p' not found or not executable" >&2; exit 1; }
  copy_with_libs "$p"
done
ld="$(ldd /bin/sh | grep -oE '/lib64/ld-linux[^ ]+' | head -1)"
[ -n "$ld" ] && mkdir -p "$root/lib64" && cp -nL "$ld" "$root/$ld"

cp "$scenarios"/* "$root/scenarios/"
mkdir -p "$root/data"
for f in $data; do
  [ -f "$f" ] || { echo "build-image: data file '$f' not found" >&2; exit 1; }
  cp "$f" "$root/data/"
done
cp "$here/guest/init" "$root/init"
chmod +x "$root/init"
echo "$kver" > "$root/etc/kernel-version"
kdeb="$(ls "$cache/debs/$kpkg_name"_*.deb | head -1)"
kpkg_version="$(dpkg-deb -f "$kdeb" Version)"
echo "$kpkg_name $kpkg_version" > "$root/etc/kernel-package"  # printed by guest/init (VLAB_KERNEL)

# 4. Pack.
(cd "$root" && find . -print0 | sort -z | cpio --null -o -H newc --quiet) | gzip -6 > "$out/initramfs.img.tmp"
mv "$out/initramfs.img.tmp" "$out/initramfs.img"
echo "build-image: $kpkg_name $kpkg_version, initramfs $(stat -c %s "$out/initramfs.img") bytes, $(find "$root" -name '*.ko' | wc -l) modules"

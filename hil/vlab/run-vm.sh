#!/usr/bin/env bash
# Boots the virtual USB lab image once and judges the run.
#
# Usage: run-vm.sh --image DIR [--share DIR] [--timeout S] [--accel auto|tcg|kvm] [--append ARGS]
#   --image   folder with vmlinux and initramfs.img (build-image.sh --out)
#   --share   host folder mounted in the guest over 9p; receives logs and results.txt
#             (default: IMAGE/share); console.log is written there too
#   --timeout whole-VM limit in seconds (default 300)
#   --accel   auto (default): KVM only when it is real VT-x/AMD-V KVM, else TCG (lab pitfall 1)
#   --append  extra kernel arguments, e.g. "vlab.only=usb_enumeration vlab.hs=1"
# Exit status: 0 only when the guest ran every scenario, printed VLAB_DONE with fail=0 and left
# through isa-debug-exit with code 1; 1 otherwise (a QEMU exit 0 means the guest powered off or
# QEMU was killed: never a pass). A missing qemu-system-x86_64 is a loud failure, not a skip.
set -uo pipefail
image="" share="" limit=300 accel=auto append=""
while [ $# -gt 0 ]; do
  case "$1" in
    --image) image="$2"; shift 2 ;;
    --share) share="$2"; shift 2 ;;
    --timeout) limit="$2"; shift 2 ;;
    --accel) accel="$2"; shift 2 ;;
    --append) append="$2"; shift 2 ;;
    *) echo "run-vm: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[ -n "$image" ] || { echo "run-vm: --image is required" >&2; exit 2; }
for f in vmlinux initramfs.img; do
  [ -s "$image/$f" ] || { echo "run-vm: $image/$f missing (run build-image.sh)" >&2; exit 1; }
done
if ! command -v qemu-system-x86_64 >/dev/null; then
  echo "################################################################################" >&2
  echo "VLAB FAILED: qemu-system-x86_64 is not installed, so the virtual USB lab did NOT run." >&2
  echo "Install the Debian package qemu-system-x86 (scripts/setup does)." >&2
  echo "################################################################################" >&2
  exit 1
fi
share="${share:-$image/share}"
rm -rf "$share"
mkdir -p "$share"

kvm_usable() {  # real hardware virtualisation only; kvm_pvm cannot run a stock kernel (pitfall 1)
  [ -r /dev/kvm ] && [ -w /dev/kvm ] || return 1
  grep -qE '\b(vmx|svm)\b' /proc/cpuinfo || return 1
  [ ! -d /sys/module/kvm_pvm ] || return 1
  return 0
}
case "$accel" in
  auto) if kvm_usable; then accel=kvm; else accel=tcg; fi ;;
  tcg | kvm) ;;
  *) echo "run-vm: --accel must be auto, tcg or kvm" >&2; exit 2 ;;
esac
if [ "$accel" = kvm ]; then
  accel_args=(-accel kvm -cpu host)
else
  accel_args=(-accel tcg,thread=multi -cpu max)
fi
echo "run-vm: accel=$accel timeout=${limit}s share=$share; host $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
start=$(date +%s.%N)
timeout --kill-after=5 "$limit" qemu-system-x86_64 -nographic -no-reboot -m 512M -smp 2 "${accel_args[@]}" \
  -kernel "$image/vmlinux" -initrd "$image/initramfs.img" \
  -append "console=ttyS0 panic=-1 init_on_alloc=0 loglevel=4 $append" \
  -device isa-debug-exit,iobase=0xf4,iosize=0x04 -nic none \
  -virtfs "local,path=$share,mount_tag=vlabshare,security_model=none,id=vlabshare" \
  </dev/null 2>&1 | tr -d '\r' > "$share/console.log"
qrc=${PIPESTATUS[0]}
wall=$(echo "$(date +%s.%N) - $start" | bc 2>/dev/null || echo "?")
# Marker lines only (pitfall 14): the console also carries kernel messages and escape sequences.
grep -aE '^(VLAB_|RESULT |METRIC |---- |run-vm)' "$share/console.log" || true
awk '/^---- last lines/{p=1} p{print} /^----$/{p=0}' "$share/console.log" | grep -av '^----' > /dev/null
done_line="$(grep -a '^VLAB_DONE ' "$share/console.log" | tail -1)"
results=$(grep -ac '^RESULT ' "$share/console.log")
fails=$(grep -ac '^RESULT .* FAIL' "$share/console.log")
echo "run-vm: qemu exit $qrc, $results scenarios, $fails failed, ${wall}s wall; host load average $(cut -d' ' -f1-3 /proc/loadavg)"
verdict=1
if [ "$qrc" = 124 ] || [ "$qrc" = 137 ]; then
  echo "VLAB FAILED: the VM ran past ${limit}s and was killed" >&2
elif [ "$qrc" = 0 ]; then
  echo "VLAB FAILED: QEMU exited 0: the guest powered off or crashed before isa-debug-exit (not a pass)" >&2
elif [ -z "$done_line" ]; then
  echo "VLAB FAILED: the guest never printed VLAB_DONE (see $share/console.log)" >&2
elif [ "$qrc" = 1 ] && [ "$fails" = 0 ] && [ "$results" -gt 0 ] && echo "$done_line" | grep -q ' fail=0 '; then
  verdict=0
else
  echo "VLAB FAILED: $fails of $results scenarios failed (QEMU exit $qrc = 2*failures+1)" >&2
fi
if [ "$verdict" != 0 ]; then
  echo "---- console tail" >&2
  tail -n 40 "$share/console.log" >&2
fi
exit $verdict

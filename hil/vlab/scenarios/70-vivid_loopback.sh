# timeout: 240
# The V4L2 camera against a real V4L2 driver: a known 12-bit HDR bracket (Y16, 1280x720) written to
# vivid's output node comes back on its capture node bit-exact through appfab's V4l2Camera (format
# negotiation, mmap streaming, software trigger, gain control, monotonic timestamps), and its HDR
# assembly matches the known radiance; then GREY, Y10 and Y12 (each listed by VIDIOC_ENUM_FMT on
# both nodes, else a FAIL) negotiated by format=NAME, a known frame bit-exact after unpacking, the
# bit depth 8/10/12, and (Y10/Y12) frames refused for out-of-range values do not stall the stream
# (vivid_loopback prints CHECK, FRAME, PHASE and METRIC lines, and the ENUM_FMT lists).
# No check depends on the guest's speed: each picture is shown by restarting the output stream
# and answered by a software trigger; the waits are for frames. The timeout above and
# vivid_loopback's 60 s per frame only catch a hang: the scenario took 22-53 s, its longest wait
# for a frame 1.45 s, with the host's load average at 16-23 (README.md, "Timing").
set -e
echo "kernel $(uname -r); guest load average $(cat /proc/loadavg)"
cap="" out=""
for n in /sys/class/video4linux/*/name; do
  case "$(cat "$n")" in
    vivid-000-vid-cap) cap="/dev/$(basename "$(dirname "$n")")" ;;
    vivid-000-vid-out) out="/dev/$(basename "$(dirname "$n")")" ;;
  esac
done
echo "capture node '$cap', output node '$out'"
[ -n "$cap" ] && [ -n "$out" ]
vivid_loopback --cap "$cap" --out "$out" --png "$VLAB_OUT/vivid_hdr.png" --frame-timeout-s 60

# timeout: 90
# The V4L2 camera against a real V4L2 driver: a known 12-bit HDR bracket (Y16, 1280x720) written to
# vivid's output node comes back on its capture node bit-exact through appfab's V4l2Camera (format
# negotiation, mmap streaming, gain control, monotonic timestamps), and its HDR assembly matches
# the known radiance; then GREY, Y10 and Y12 (each listed by VIDIOC_ENUM_FMT on both nodes, else a
# FAIL) negotiated by format=NAME, a known frame bit-exact after unpacking, the bit depth 8/10/12,
# and (Y10/Y12) frames refused for out-of-range values do not stall the stream
# (vivid_loopback prints CHECK and METRIC lines, and the ENUM_FMT lists).
set -e
cap="" out=""
for n in /sys/class/video4linux/*/name; do
  case "$(cat "$n")" in
    vivid-000-vid-cap) cap="/dev/$(basename "$(dirname "$n")")" ;;
    vivid-000-vid-out) out="/dev/$(basename "$(dirname "$n")")" ;;
  esac
done
echo "capture node '$cap', output node '$out'"
[ -n "$cap" ] && [ -n "$out" ]
vivid_loopback --cap "$cap" --out "$out" --png "$VLAB_OUT/vivid_hdr.png"

# timeout: 300
# Round-trip latency (64-byte frames) and echo throughput (4096-byte frames) over usb: and hid:.
# Prints METRIC lines; the latency CDFs go to the share as SVG. 500 round trips per link: with the
# host loaded (load average ~22 and a core kept busy) this took 94 s, so the timeout is a hang guard.
. /scenarios/gadget.inc
gadget_start echo || exit 1
rc=0
bench_usb_link --uri "usb:1209:0001/$VLAB_SERIAL" --rounds 500 --seconds 2 --svg "$VLAB_OUT/usb_rtt.svg" || rc=1
bench_usb_link --uri "hid:1209:0001/$VLAB_SERIAL" --rounds 500 --seconds 2 --svg "$VLAB_OUT/hid_rtt.svg" || rc=1
gadget_stop
exit $rc

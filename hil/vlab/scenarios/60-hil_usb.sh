# timeout: 240
# The firmware's HIL scenarios (bin/appfab_hil, rig "usb") against the linux-gadget board,
# once over usb: (vendor bulk, libusb) and once over hid: (hidraw, hidapi). long_program is left
# out: on a real-time board it takes ten real minutes (it runs on the sim rig in simulated time).
. /scenarios/gadget.inc
gadget_start instrument || exit 1
rc=0
for scheme in usb hid; do
  appfab_hil --rig usb --device "$scheme:1209:0001/$VLAB_SERIAL" --report "$VLAB_OUT/hil_$scheme.json" \
    --only hello_version --only invalid_programs --only hdr_event_log --only abort_mid_exposure \
    --only heartbeat_loss --only bad_frames
  r=$?
  echo "appfab_hil over $scheme: exit $r"
  [ "$r" -eq 0 ] || rc=1
done
gadget_stop
exit $rc

"""The LCM channels of the station boundary (the hardware station, the driver, the camera
publisher and the software-in-the-loop process all use these names)."""

COMMAND_CHANNEL = "VFM_COMMAND"  # lcmt_vfm_command, hardware station -> driver / SIL
STATUS_CHANNEL = "VFM_STATUS"  # lcmt_vfm_status, driver / SIL -> hardware station
CAMERA_CHANNEL = "VFM_CAMERA"  # drake lcmt_image_array, camera publisher / SIL -> station
POSE_CHANNEL = "VFM_POSE"  # lcmt_vfm_pose, `vfm-drake probe`'s pose estimates (its log)
SEGMENT_CHANNEL = "VFM_PROBE_SEGMENT"  # lcmt_vfm_probe_segment, the probe's segment markers

"""The LCM channels of the station boundary (the hardware station, the driver, the camera
publisher and the software-in-the-loop process all use these names), and the socket
receive buffer a process on the camera's URL needs."""

COMMAND_CHANNEL = "VFM_COMMAND"  # lcmt_vfm_command, hardware station -> driver / SIL
STATUS_CHANNEL = "VFM_STATUS"  # lcmt_vfm_status, driver / SIL -> hardware station
CAMERA_CHANNEL = "VFM_CAMERA"  # drake lcmt_image_array, camera publisher / SIL -> station
POSE_CHANNEL = "VFM_POSE"  # lcmt_vfm_pose, `vfm-drake probe`'s pose estimates (its log)
SEGMENT_CHANNEL = "VFM_PROBE_SEGMENT"  # lcmt_vfm_probe_segment, the probe's segment markers

# The socket receive buffer a process on a camera's URL needs [bytes]: multicast brings
# the camera's frames to every socket of the group, whatever it subscribes to, and the
# default 208 KiB holds one 640x480 JPEG frame (140 KiB), so a process busy for a frame
# period lost them (a third of a probe's frames through the SIL at 640x480), or the
# commands among them. The kernel caps it at net.core.rmem_max.
CAMERA_RECEIVE_BUFFER_BYTES = 4 * 2**20


def with_receive_buffer(url: str, size_bytes: int = CAMERA_RECEIVE_BUFFER_BYTES) -> str:
    """``url`` with ``recv_buf_size=size_bytes`` [bytes] when it is udpm:// and names no
    receive buffer itself; any other URL unchanged."""
    if not url.startswith("udpm://") or "recv_buf_size=" in url:
        return url
    return f"{url}{'&' if '?' in url else '?'}recv_buf_size={int(size_bytes)}"

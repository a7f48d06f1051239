"""ROS 2 message definitions (`ros2msg` schema text) for the messages a contract log holds.

The field lists are those of the ROS 2 interface packages (sensor_msgs, std_msgs, geometry_msgs, tf2_msgs,
builtin_interfaces). A schema is the top-level definition followed by every dependency, each after a line of
80 `=` and a `MSG: package/Name` line: the concatenation `ros2 bag record -s mcap` writes, which Foxglove,
the mcap CLI and mcap_ros2 decode. Comments of the upstream .msg files are left out (decoders ignore them).
"""
from __future__ import annotations

_TIME = """\
int32 sec
uint32 nanosec
"""

_HEADER = """\
builtin_interfaces/Time stamp
string frame_id
"""

_IMAGE = """\
std_msgs/Header header
uint32 height
uint32 width
string encoding
uint8 is_bigendian
uint32 step
uint8[] data
"""

_COMPRESSED_IMAGE = """\
std_msgs/Header header
string format
uint8[] data
"""

_REGION_OF_INTEREST = """\
uint32 x_offset
uint32 y_offset
uint32 height
uint32 width
bool do_rectify
"""

_CAMERA_INFO = """\
std_msgs/Header header
uint32 height
uint32 width
string distortion_model
float64[] d
float64[9] k
float64[9] r
float64[12] p
uint32 binning_x
uint32 binning_y
RegionOfInterest roi
"""

_VECTOR3 = """\
float64 x
float64 y
float64 z
"""

_QUATERNION = """\
float64 x 0
float64 y 0
float64 z 0
float64 w 1
"""

_TRANSFORM = """\
Vector3 translation
Quaternion rotation
"""

_TRANSFORM_STAMPED = """\
std_msgs/Header header
string child_frame_id
Transform transform
"""

_TF_MESSAGE = """\
geometry_msgs/TransformStamped[] transforms
"""

_STRING = """\
string data
"""

_DEFS = {
    "builtin_interfaces/Time": _TIME,
    "std_msgs/Header": _HEADER,
    "sensor_msgs/Image": _IMAGE,
    "sensor_msgs/CompressedImage": _COMPRESSED_IMAGE,
    "sensor_msgs/RegionOfInterest": _REGION_OF_INTEREST,
    "sensor_msgs/CameraInfo": _CAMERA_INFO,
    "geometry_msgs/Vector3": _VECTOR3,
    "geometry_msgs/Quaternion": _QUATERNION,
    "geometry_msgs/Transform": _TRANSFORM,
    "geometry_msgs/TransformStamped": _TRANSFORM_STAMPED,
    "tf2_msgs/TFMessage": _TF_MESSAGE,
    "std_msgs/String": _STRING,
}

# Dependencies in the depth-first order rosbag2 lists them (each type once).
_DEPS = {
    "sensor_msgs/Image": ["std_msgs/Header", "builtin_interfaces/Time"],
    "sensor_msgs/CompressedImage": ["std_msgs/Header", "builtin_interfaces/Time"],
    "sensor_msgs/CameraInfo": ["std_msgs/Header", "builtin_interfaces/Time", "sensor_msgs/RegionOfInterest"],
    "tf2_msgs/TFMessage": [
        "geometry_msgs/TransformStamped", "std_msgs/Header", "builtin_interfaces/Time",
        "geometry_msgs/Transform", "geometry_msgs/Vector3", "geometry_msgs/Quaternion",
    ],
    "std_msgs/String": [],
}

_SEPARATOR = "=" * 80

IMAGE = "sensor_msgs/msg/Image"
COMPRESSED_IMAGE = "sensor_msgs/msg/CompressedImage"
CAMERA_INFO = "sensor_msgs/msg/CameraInfo"
TF_MESSAGE = "tf2_msgs/msg/TFMessage"
STRING = "std_msgs/msg/String"


def short_name(type_name: str) -> str:
    """'sensor_msgs/msg/Image' or 'sensor_msgs/Image' -> 'sensor_msgs/Image'."""
    parts = type_name.strip().split("/")
    return f"{parts[0]}/{parts[-1]}" if len(parts) >= 2 else type_name.strip()


def full_name(type_name: str) -> str:
    """'sensor_msgs/Image' or 'sensor_msgs/msg/Image' -> 'sensor_msgs/msg/Image' (the name ROS 2 tools use)."""
    parts = type_name.strip().split("/")
    return f"{parts[0]}/msg/{parts[-1]}" if len(parts) >= 2 else type_name.strip()


def schema_text(type_name: str) -> str:
    """The concatenated `ros2msg` definition of `type_name` (e.g. 'sensor_msgs/msg/Image')."""
    key = short_name(type_name)
    if key not in _DEPS:
        raise KeyError(f"no message definition for {type_name}")
    text = _DEFS[key]
    for dep in _DEPS[key]:
        text += f"{_SEPARATOR}\nMSG: {dep}\n{_DEFS[dep]}"
    return text

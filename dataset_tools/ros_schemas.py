"""ROS 2 message definitions (``ros2msg`` text) of the types the MCAP importer reads.

An MCAP file recorded by ``ros2 bag record`` carries each topic's message definition as
a schema; these are the same texts, used to write recordings without a ROS install (the
tests, the benchmark, :mod:`dataset_tools.bag_synth`). Dependencies follow the main
definition in ``MSG:`` sections, the layout ``ros2 bag`` and ``mcap_ros2`` use.
"""

from __future__ import annotations

_SEP = "=" * 80

_DEFS: dict[str, str] = {
    "builtin_interfaces/Time": "int32 sec\nuint32 nanosec\n",
    "std_msgs/Header": "builtin_interfaces/Time stamp\nstring frame_id\n",
    "std_msgs/String": "string data\n",
    "sensor_msgs/Image": (
        "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\n"
        "uint8 is_bigendian\nuint32 step\nuint8[] data\n"
    ),
    "sensor_msgs/CompressedImage": "std_msgs/Header header\nstring format\nuint8[] data\n",
    "sensor_msgs/JointState": (
        "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\n"
        "float64[] effort\n"
    ),
    "geometry_msgs/Point": "float64 x\nfloat64 y\nfloat64 z\n",
    "geometry_msgs/Quaternion": "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n",
    "geometry_msgs/Pose": "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
    "geometry_msgs/PoseStamped": "std_msgs/Header header\ngeometry_msgs/Pose pose\n",
}

_DEPS: dict[str, tuple[str, ...]] = {
    "std_msgs/Header": ("builtin_interfaces/Time",),
    "sensor_msgs/Image": ("std_msgs/Header",),
    "sensor_msgs/CompressedImage": ("std_msgs/Header",),
    "sensor_msgs/JointState": ("std_msgs/Header",),
    "geometry_msgs/Pose": ("geometry_msgs/Point", "geometry_msgs/Quaternion"),
    "geometry_msgs/PoseStamped": ("std_msgs/Header", "geometry_msgs/Pose"),
}

#: Schema names ``ros2 bag`` writes (``pkg/msg/Type``) keyed by their short form.
SCHEMA_NAMES: dict[str, str] = {k: k.replace("/", "/msg/") for k in _DEFS}


def _closure(name: str) -> list[str]:
    out: list[str] = []
    for dep in _DEPS.get(name, ()):
        for d in [*_closure(dep), dep]:
            if d not in out:
                out.append(d)
    return out


def msgdef(name: str) -> str:
    """The full ``ros2msg`` schema text of ``name`` (e.g. ``"sensor_msgs/Image"``).

    Raises:
        KeyError: ``name`` is not one of the types defined here.
    """
    parts = [_DEFS[name]]
    parts += [f"{_SEP}\nMSG: {dep}\n{_DEFS[dep]}" for dep in _closure(name)]
    return "\n".join(parts)


def short_type(schema_name: str) -> str:
    """``"sensor_msgs/msg/Image"`` -> ``"sensor_msgs/Image"`` (either form accepted)."""
    return schema_name.replace("/msg/", "/")

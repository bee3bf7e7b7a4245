"""The SLAM (every module but its Drake adapter) and the servo law import and run with pydrake unimportable."""

import subprocess
import sys
import textwrap

SCRIPT = textwrap.dedent('''
    import importlib
    import pkgutil
    import sys


    class NoDrake:
        """Refuses every import of pydrake, as on a machine without Drake."""

        def find_spec(self, name, path=None, target=None):
            if name == "pydrake" or name.startswith("pydrake."):
                raise ImportError(f"{name} is unimportable here")
            return None


    sys.meta_path.insert(0, NoDrake())
    try:
        import pydrake  # noqa: F401
        raise SystemExit("pydrake was imported")
    except ImportError:
        pass

    import cv2
    import numpy as np

    import ts_drake.slam
    from ts_drake.sensors.camera_config import CameraConfig, left_camera_mount_matrix

    modules = [m.name for m in pkgutil.iter_modules(ts_drake.slam.__path__) if m.name != "system"]
    for name in modules:
        importlib.import_module(f"ts_drake.slam.{name}")
    from types import SimpleNamespace

    from ts_drake.servo.law import ServoLaw, trajectory_servoing_law
    from ts_drake.slam.camera_model import stereo_rig
    from ts_drake.slam.estimator import StereoSlam

    # A textured wall 3.34 m ahead, seen by the stereo pair: the right image is the left one shifted by
    # the disparity fx B / Z = 8 px.
    camera = CameraConfig()
    rig = stereo_rig(camera)
    depth = rig.fx_baseline / 8.0
    texture = np.random.default_rng(0).integers(0, 256, (60, 80), dtype=np.uint8)
    left = cv2.GaussianBlur(cv2.resize(texture, (rig.width + 8, rig.height), interpolation=cv2.INTER_NEAREST),
                            (3, 3), 0)
    left, right = left[:, :-8], left[:, 8:]
    slam = StereoSlam(rig, seed=0, camera_mount=left_camera_mount_matrix(camera))
    first = slam.process(0, 0.0, left, right)
    second = slam.process(1, 1 / 30, left, right)
    assert first.status == "initialised" and second.status == "ok", (first.status, second.status)
    assert len(second.ids) > 100 and set(second.ids) <= set(first.ids)
    assert np.allclose(second.T_MC, np.eye(4), atol=1e-3), second.T_MC
    assert abs(np.median(second.depth) / depth - 1) < 0.01, np.median(second.depth)

    law = ServoLaw.for_camera(camera, gain=5.0)
    ids = np.arange(20)
    uv = np.column_stack([np.linspace(100, 500, 20), np.full(20, 240.0)])
    tracked = SimpleNamespace(ids=ids, uv=uv + [2.0, 0.0], depth=np.full(20, 3.0))
    desired = SimpleNamespace(ids=ids, uv=uv, depth=np.full(20, 3.0))
    command = trajectory_servoing_law(tracked, desired, (0.3, 0.0), law)
    # The features sit 2 px right of where they should be: the robot turns right (w < 0), which moves the
    # image left.
    assert command.v == 0.3 and command.w < 0, command
    assert not any(m == "pydrake" or m.startswith("pydrake.") for m in sys.modules)
    print("ok", len(modules))
''')


def test_the_slam_and_the_servo_law_run_without_drake():
    done = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout.startswith("ok")

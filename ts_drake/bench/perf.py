"""`ts-drake bench-perf`: where a camera run's time goes, and whether it grows along 100 m.

Two closed-loop `ts` runs at the scenario's settings (default 640x480 stereo, 30 Hz),
each in its own process: the main job (diagrams/default.yaml, a long template) for the
per-frame time by stage and the real-time factor, and three laps of a 33 m loop
(diagrams/ts_loop_100m.yaml) for the growth of per-frame cost and memory. Wall time and
resident memory are sampled every 0.5 s of simulated time; the stages are timed inside
the systems: render (the frame grabber's image evaluation), SLAM front end (ORB detection
and stereo matching), SLAM tracking, SLAM back end (local bundle adjustment), the TS law,
and the rest of the diagram (the wall time of a 0.5 s chunk minus those, per frame).
"""

import ctypes
import dataclasses
import os
import time
from dataclasses import dataclass

import numpy as np

from ts_drake import se2
from ts_drake.child_process import in_fresh_process

STAGES = ("render", "slam_frontend", "slam_tracking", "slam_backend", "ts_law", "mcap_record", "rest")
GROWTH_FRACTION = 0.10  # compare the last 10 % of the run with the first 10 %


def resident_mb():
    """This process's resident memory [MB] (Linux /proc)."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6


class _MallInfo2(ctypes.Structure):
    _fields_ = [(name, ctypes.c_size_t) for name in ("arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks",
                                                      "fsmblks", "uordblks", "fordblks", "keepcost")]


try:
    _mallinfo2 = ctypes.CDLL("libc.so.6").mallinfo2
    _mallinfo2.restype = _MallInfo2
except (OSError, AttributeError):  # not glibc, or older than 2.33
    _mallinfo2 = None


def heap_in_use_mb():
    """Memory held by live malloc allocations [MB] (glibc's mallinfo2, all arenas), or NaN without it.

    That is C, C++ and numpy buffers, not Python's small objects (pymalloc keeps those in
    arenas of its own). Resident memory also counts what was freed but kept by the
    allocator, so the two together tell growing data from allocator retention.
    """
    if _mallinfo2 is None:
        return float("nan")
    info = _mallinfo2()
    return (info.uordblks + info.hblkhd) / 1e6


@dataclass
class Profile:
    """One profiled run: per-chunk series (every 0.5 s of simulated time) and per-frame stage seconds."""

    name: str
    metrics: dict
    chunk_end: np.ndarray  # sim time at the end of each chunk [s]
    chunk_wall: np.ndarray  # wall seconds of each chunk
    chunk_frames: np.ndarray  # camera frames captured in each chunk
    chunk_stage: dict  # stage -> seconds spent in each chunk (rest included)
    chunk_rss_mb: np.ndarray  # resident memory at the end of each chunk
    chunk_heap_mb: np.ndarray  # malloc'd memory in use at the end of each chunk
    chunk_distance_m: np.ndarray  # distance travelled along g* at the end of each chunk
    chunk_pose: np.ndarray  # g* (x, y, theta) at the end of each chunk
    frame_stage: dict  # stage -> seconds per frame (rest: per-frame mean within its chunk)

    def chunk_seconds_per_frame(self):
        """Wall seconds per camera frame in each chunk (a chunk without frames counts its whole wall)."""
        return self.chunk_wall / np.maximum(self.chunk_frames, 1)


def _binned(times, seconds, edges):
    return np.histogram(np.asarray(times, float), bins=edges, weights=np.asarray(seconds, float))[0]


def profilable_scenario(scenario_file, scenario_text=""):
    """The scenario, if it runs the SLAM on rendered images (what the benchmark times); else BenchError."""
    from ts_drake.bench.store import BenchError
    from ts_drake.methods import METHODS
    from ts_drake.scenario import load_scenario, needs_images

    scenario = load_scenario(scenario_file, scenario_text)
    if not needs_images(scenario) or not METHODS[scenario.method].runs_slam:
        raise BenchError(f"bench-perf: {scenario_file} must run the SLAM on images (method slam, ts or ts_po "
                         f"with tracker features), not method {scenario.method}")
    return scenario


def profile(scenario_file, scenario_text="", name=""):
    """Runs the scenario in this process and times it (call in a fresh process: see measure())."""
    from ts_drake.simulation import run

    scenario = profilable_scenario(scenario_file, scenario_text)
    samples, handles = [(0.0, time.perf_counter(), resident_mb(), heap_in_use_mb())], {}

    def on_advance(loop, simulator):
        handles["loop"] = loop
        samples.append((simulator.get_context().get_time(), time.perf_counter(), resident_mb(), heap_in_use_mb()))

    result = run(scenario, replay=False, progress=True, on_advance=on_advance)
    loop, recording = handles["loop"], result.log.recording
    steps = loop.controller.steps if loop.method.controller == "servo" else []
    ends, walls, rss, heap = (np.array(x) for x in zip(*samples))
    walls[0] = walls[-1] - result.metrics["wall_time_s"]  # the simulation's start, after the diagram was built
    edges = ends.copy()
    edges[-1] += 1e-9
    rate = scenario.camera.rate_hz
    rendered = loop.camera_consumer.render_seconds
    frame_times = np.arange(len(rendered)) / rate
    frames = np.histogram(frame_times, bins=edges)[0]
    slam = loop.slam.frame_records
    slam_t = [r.time for r in slam]
    per_frame = {
        "render": np.array(rendered),
        "slam_frontend": np.array([r.timings.get("detection", 0.0) + r.timings.get("stereo", 0.0) for r in slam]),
        "slam_tracking": np.array([r.timings.get("tracking", 0.0) for r in slam]),
        "slam_backend": np.array([r.timings.get("backend", 0.0) for r in slam]),
        "ts_law": np.array([s.seconds for s in steps]),
        "mcap_record": np.array(recording.image_seconds if recording else []),
    }
    times = {"render": frame_times, "slam_frontend": slam_t, "slam_tracking": slam_t, "slam_backend": slam_t,
             "ts_law": [s.time for s in steps], "mcap_record": [i.time for i in recording.images] if recording else []}
    chunk_stage = {k: _binned(times[k], per_frame[k], edges) for k in per_frame}
    chunk_wall = np.diff(walls)
    chunk_stage["rest"] = chunk_wall - sum(chunk_stage.values())
    per_frame["rest"] = np.repeat(chunk_stage["rest"] / np.maximum(frames, 1), frames)
    distance = np.interp(ends[1:], loop.trajectory.times, se2.travelled(loop.trajectory.poses))
    pose = loop.trajectory.poses_at(ends[1:])
    metrics = {**result.metrics, "slam_map_mb": loop.slam.estimator.map.nbytes() / 1e6, **_time_mcap(result.log)}
    return Profile(name or str(scenario_file), metrics, ends[1:], chunk_wall, frames, chunk_stage, rss[1:], heap[1:],
                   distance, pose, per_frame)


def _time_mcap(log):
    """{"mcap_record_s", "mcap_write_s", "mcap_mb"} of the run's MCAP log (outputs.mcap), or {} without one."""
    if log.recording is None:
        return {}
    from ts_drake.report.mcap_log import mcap_bytes

    start = time.perf_counter()
    size = len(mcap_bytes(log))
    return {"mcap_record_s": float(np.sum(log.recording.image_seconds)), "mcap_write_s": time.perf_counter() - start,
            "mcap_mb": size / 1e6}


def measure(scenario_file, scenario_text="", name=""):
    """profile() in a fresh process (Drake's Python systems are never freed in-process)."""
    return in_fresh_process(profile, str(scenario_file), scenario_text, name)


def stage_medians_ms(p: Profile):
    """Median ms per frame of each stage; the back end also as its mean per frame (it runs on keyframes)."""
    out = {k: 1e3 * float(np.median(v)) if len(v) else 0.0 for k, v in p.frame_stage.items()}
    backend = p.frame_stage["slam_backend"]
    out["slam_backend_mean"] = 1e3 * float(np.mean(backend)) if len(backend) else 0.0
    out["total"] = 1e3 * float(np.median(p.chunk_seconds_per_frame()[p.chunk_frames > 0]))
    return out


def same_place_earlier(pose, distance, index, min_gap_m, first=0, radius_m=0.3, heading_rad=0.3):
    """The first chunk from `first` on at which g* passed where it is at chunk `index`, in the same
    direction and at least `min_gap_m` of path earlier (None if it never did): the same views."""
    earlier = np.nonzero(distance <= distance[index] - min_gap_m)[0]
    earlier = earlier[earlier >= first]
    gap = np.linalg.norm(pose[earlier, :2] - pose[index, :2], axis=1)
    aligned = np.abs(se2.wrap_angle(pose[earlier, 2] - pose[index, 2])) < heading_rad
    match = (gap < radius_m) & aligned
    if not match.any():
        return None
    # The closest chunk of the first pass that came this near.
    first_pass = match & (distance[earlier] <= distance[earlier[match][0]] + 2 * radius_m)
    return int(earlier[first_pass][np.argmin(gap[first_pass])])


def growth(p: Profile, fraction=GROWTH_FRACTION):
    """Per-frame wall cost, resident memory and heap in use, last `fraction` of the run over the first.

    A frame's cost depends on what the cameras see, so where the path revisits its own stretch
    (a loop driven several times), the last `fraction` is also compared with the same stretch
    when first driven: `cost_same_place_*` (absent if the path does not return).
    """
    n = max(1, int(round(fraction * len(p.chunk_wall))))
    skip = 1  # the first chunk holds the SLAM's initialisation
    per_frame = p.chunk_seconds_per_frame()
    first, last = slice(skip, skip + n), slice(len(per_frame) - n, None)
    out = {"cost_first_ms": 1e3 * float(np.median(per_frame[first])),
           "cost_last_ms": 1e3 * float(np.median(per_frame[last])),
           "cost_ratio": float(np.median(per_frame[last]) / np.median(per_frame[first])),
           "rss_first_mb": float(np.mean(p.chunk_rss_mb[first])), "rss_last_mb": float(np.mean(p.chunk_rss_mb[last])),
           "rss_ratio": float(np.mean(p.chunk_rss_mb[last]) / np.mean(p.chunk_rss_mb[first])),
           "heap_first_mb": float(np.mean(p.chunk_heap_mb[first])),
           "heap_last_mb": float(np.mean(p.chunk_heap_mb[last])),
           "heap_ratio": float(np.mean(p.chunk_heap_mb[last]) / np.mean(p.chunk_heap_mb[first]))}
    gap = 2 * fraction * p.chunk_distance_m[-1]
    matches = [same_place_earlier(p.chunk_pose, p.chunk_distance_m, i, gap, skip) for i in range(len(per_frame))[last]]
    if all(m is not None for m in matches):
        out["cost_same_place_first_ms"] = 1e3 * float(np.median(per_frame[matches]))
        out["cost_same_place_ratio"] = float(np.median(per_frame[last]) / np.median(per_frame[matches]))
    return out


def law_ms(counts=(50, 100, 200, 300), repeats=2000, options=None):
    """{features: (median ms, p90 ms)} of the TS law (eq. 13) on real features.

    The features are exact projections of wall points seen along STT, with the desired set
    from the pose 0.2 s earlier, so ids, pixels and depths are those of a control step.
    With TS+ `options` (ServoLaw fields), the desired set is a pool taken 2 s earlier seen from
    that pose (so the depth weights have their sensitivities), and the law gets the previous w
    and the motion applied since the image (smoothing and latency compensation).
    """
    from ts_drake import noise
    from ts_drake.features.ground_truth import visible_features, wall_points
    from ts_drake.scenario import load_scenario
    from ts_drake.sensors.camera import left_camera_pose
    from ts_drake.servo.generator import desired_feature_set, pool_from
    from ts_drake.servo.law import ServoLaw, trajectory_servoing_law
    from ts_drake.trajectory.desired import make_trajectory

    scenario = load_scenario(None, "{trajectory: {name: STT}}")
    g = make_trajectory(scenario.trajectory)
    points = wall_points(20000, seed=0)
    law = ServoLaw.for_camera(scenario.camera, 7.0, **(options or {}))
    tracked = visible_features(points, g.pose(5.0), scenario.camera)
    desired = visible_features(points, g.pose(4.8), scenario.camera)
    extra = {}
    if options:
        pool = pool_from(visible_features(points, g.pose(2.8), scenario.camera), g.pose(2.8))
        desired = desired_feature_set(pool, g, 4.8, left_camera_pose(scenario.camera), scenario.camera)
        extra = {"previous_w": 0.1, "applied_motion": np.array([0.008, 0.0, 0.003])}
    out = {}
    for n in counts:
        keep = np.sort(noise.generator(n).choice(len(tracked), size=min(n, len(tracked)), replace=False))
        subset = dataclasses.replace(tracked, ids=tracked.ids[keep], uv=tracked.uv[keep], depth=tracked.depth[keep])
        seconds = []
        for _ in range(repeats):
            start = time.perf_counter()
            command = trajectory_servoing_law(subset, desired, (0.3, 0.1), law, **extra)
            seconds.append(time.perf_counter() - start)
        ms = 1e3 * np.array(seconds)
        out[command.matched] = (float(np.median(ms)), float(np.percentile(ms, 90)))
    return out


# TS+'s law with every option on, one row per weighting (bench-perf's "TS+ law" table).
TS_PLUS_LAWS = {weighting: {"linear_velocity": True, "weighting": weighting, "smoothing_s": 0.05}
                for weighting in ("depth", "huber", "tukey")}

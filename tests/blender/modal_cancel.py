"""Blender with its UI, under xvfb-run (tests/blender/modal_cancel.sh): Sharp
Remesh invoked as from the UI runs modally on a worker thread and Esc, sent
by xdotool, cancels it. Records how far apart the window manager's timers
fired meanwhile (how long the UI was unresponsive), writes JSON and quits.

    blender --factory-startup --python modal_cancel.py -- ZIP MESH.off OUT.json CANCEL(0|1)"""
import json
import sys
import time
from pathlib import Path

import addon_utils
import bpy
import numpy as np

args = sys.argv[sys.argv.index("--") + 1:]
CUBES = 200
zip_path, mesh_path, out, cancel = Path(args[0]), Path(args[1]), Path(args[2]), args[3] == "1"
bpy.ops.preferences.addon_install(filepath=str(zip_path), overwrite=True)
addon_utils.enable("shrec_blender", default_set=True)
words = mesh_path.read_text().split()
nv, nf = int(words[1]), int(words[2])
v = np.array(words[4:4 + 3 * nv], dtype=np.float32).reshape(nv, 3)
f = np.array(words[4 + 3 * nv:], dtype=np.int64).reshape(nf, 4)[:, 1:]
me = bpy.data.meshes.new("part")
me.from_pydata(v.tolist(), [], f.tolist())
obj = bpy.data.objects.new("part", me)
bpy.context.collection.objects.link(obj)
state = {"beats": [], "started": None, "result": None}


def start():
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == "VIEW_3D")
    with bpy.context.temp_override(window=window, area=area, active_object=obj,
                                   selected_objects=[obj]):
        bpy.context.view_layer.objects.active = obj
        r = bpy.ops.object.shrec_remesh("INVOKE_DEFAULT", cubes=CUBES)
    state["invoke"] = sorted(r)
    state["started"] = time.perf_counter()
    print("SHREC_MODAL_STARTED", flush=True)  # the shell sends Esc after this
    return None


def beat():
    # A timer of the window manager: it fires only while the UI is not blocked.
    state["beats"].append(time.perf_counter())
    running = any(o.name == "part sharp" for o in bpy.data.objects)
    if state["started"] and (running or time.perf_counter() - state["started"] > 20):
        finish()
        return None
    if state["started"] and cancel and time.perf_counter() - state["started"] > 12:
        finish()
        return None
    return 0.05


def finish():
    beats = np.diff(state["beats"]) if len(state["beats"]) > 1 else np.array([0.0])
    record = {
        "invoke": state["invoke"],
        "result_object": any(o.name == "part sharp" for o in bpy.data.objects),
        "seconds": time.perf_counter() - state["started"],
        "longest_gap_between_ui_timers": float(beats.max()),
        "timer_beats": len(state["beats"]),
        # Where the longest gap ended, in seconds after the invoke.
        "longest_gap_ends_at": float(state["beats"][int(beats.argmax()) + 1] - state["started"])
        if len(state["beats"]) > 1 else 0.0,
    }
    out.write_text(json.dumps(record))
    print("SHREC_MODAL_JSON", json.dumps(record), flush=True)
    bpy.ops.wm.quit_blender()


bpy.app.timers.register(start, first_interval=2.0)
bpy.app.timers.register(beat, first_interval=2.5)

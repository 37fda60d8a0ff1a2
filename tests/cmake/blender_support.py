# What the Blender oracle scripts (tests/cmake/*_blender_oracle.py) share: the arguments after
# Blender's "--", a mocap command's JSON output, and Blender 3.4's BVH importer made to run on
# Python 3.11 (it opens files with mode 'rU', which 3.11 removed: open() is wrapped to map it
# to 'r'). Each script puts its own folder on sys.path and imports this.
import builtins
import json
import subprocess
import sys


def script_args(count, usage):
    """The arguments after '--'; exits 2 with `usage` when there are fewer than `count`."""
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) < count:
        print("usage: " + usage)
        sys.exit(2)
    return argv


def run_json(command, **kwargs):
    """The JSON a command (a list: program and arguments) prints; it must exit 0."""
    return json.loads(subprocess.run(command, check=True, capture_output=True, text=True,
                                     **kwargs).stdout)


def bvh_importer():
    """io_anim_bvh's import_bvh, with open() taking mode 'rU' again."""
    opened = builtins.open

    def open_ru(file, mode="r", *args, **kwargs):
        return opened(file, mode.replace("U", "") if isinstance(mode, str) else mode, *args,
                      **kwargs)

    builtins.open = open_ru
    from io_anim_bvh import import_bvh
    return import_bvh

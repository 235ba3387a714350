"""Reference implementations the tests compare against, each run out of process."""
import json
import pathlib
import subprocess
import sys

OPENSIM_ORACLE = pathlib.Path(__file__).parent / "opensim_oracle.py"
OPENSIM_FILES = pathlib.Path(__file__).parent / "opensim_files.py"   # OpenSim writes .sto files


def ask_opensim(request, script: pathlib.Path = OPENSIM_ORACLE):
    """Send ``request`` to the OpenSim process ``script`` and return its JSON answer."""
    out = subprocess.run([sys.executable, str(script)], input=json.dumps(request),
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout)

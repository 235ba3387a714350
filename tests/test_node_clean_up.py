"""A node process's end (ros_common.spin): a node whose clean-up hangs after SIGTERM still ends,
by SIGALRM, CLEAN_UP_DEADLINE s later (a job killed with SIGKILL sends its nodes SIGTERM and
nothing else), and a node that cleans up ends at once with status 0."""
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from pitch_model.node.ros_common import CLEAN_UP_DEADLINE

NODE = textwrap.dedent("""
    import sys, time
    from rclpy.node import Node
    from pitch_model.node.ros_common import spin

    class Node_(Node):
        def __init__(self):
            super().__init__("clean_up_probe")
            self.create_timer(0.05, lambda: print("spinning", flush=True))

        def destroy_node(self):
            if sys.argv[1] == "hang":
                time.sleep(120)
            super().destroy_node()

    spin(Node_)
""")


def stop_after_spinning(how: str) -> tuple[int, float]:
    """(exit status, s from SIGTERM to the exit) of the probe node."""
    process = subprocess.Popen([sys.executable, "-c", NODE, how], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               text=True, env=os.environ.copy())
    try:
        assert "spinning" in process.stdout.readline()
        start = time.monotonic()
        process.send_signal(signal.SIGTERM)
        status = process.wait(timeout=CLEAN_UP_DEADLINE + 20)
        return status, time.monotonic() - start
    finally:
        process.kill()
        process.communicate()


@pytest.mark.parametrize("how", ["hang", "clean"])
def test_a_node_ends_after_sigterm_even_if_its_clean_up_hangs(how):
    status, after = stop_after_spinning(how)
    if how == "hang":
        assert status == -signal.SIGALRM
        assert CLEAN_UP_DEADLINE - 0.5 < after < CLEAN_UP_DEADLINE + 10.0
    else:
        assert status == 0 and after < CLEAN_UP_DEADLINE - 0.5

"""ros_common.call_and_wait over real DDS: a query of the model node left unanswered is sent again
(Fast DDS drops a response whose reader the server has not matched yet); a solve is sent once."""
import threading
import time

import pytest
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node

from pitch_interfaces.srv import GetModel, SolveCase
from pitch_model.node.ros_common import ServiceCallError, call_and_wait

from conftest import RosGraph


class FirstRequestHangs(Node):
    """Serves ``srv_type``: the first request waits until :attr:`release` is set, the later ones answer at once."""

    def __init__(self, srv_type, context):
        super().__init__("first_request_hangs", context=context)
        self.arrivals, self.release, self.released = [], threading.Event(), threading.Event()
        self.create_service(srv_type, "~/service", self.on_request, callback_group=ReentrantCallbackGroup())

    def on_request(self, request, response):
        self.arrivals.append(time.monotonic())
        if len(self.arrivals) == 1:
            self.release.wait(30)
            self.released.set()
        response.success = True
        return response


def close(graph, server):
    """Release the first request and give its answer time to leave before the graph is destroyed
    (rclpy's executor shutdown does not wait for running callbacks)."""
    server.release.set()
    server.released.wait(5)
    time.sleep(0.2)
    graph.close()


def serve(srv_type):
    graph = RosGraph(lambda context: FirstRequestHangs(srv_type, context))
    return graph, graph.nodes[0], graph.client.create_client(srv_type, "/first_request_hangs/service")


def test_an_unanswered_query_is_sent_again_and_its_answer_returned():
    graph, server, client = serve(GetModel)
    try:
        start = time.monotonic()
        answer = call_and_wait(client, GetModel.Request(), timeout=20.0, resend_after=0.2)
        assert answer.success
        assert len(server.arrivals) >= 2
        assert time.monotonic() - start < 10.0   # not the first request's 30 s hang
    finally:
        close(graph, server)


def test_a_solve_is_sent_once_and_times_out_saying_so():
    graph, server, client = serve(SolveCase)
    try:
        with pytest.raises(ServiceCallError, match="did not answer within 1.5 s"):
            call_and_wait(client, SolveCase.Request(), timeout=1.5, resend_after=0.2)
        assert len(server.arrivals) == 1
    finally:
        close(graph, server)

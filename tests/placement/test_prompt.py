"""The placement step answered by a person: the instructions and replies (cassl.placement.prompt), and
`cassl placement` serving `placement` to a client while its console input comes from a pipe."""

from __future__ import annotations

import math
import signal
import subprocess
import sys

import pytest

from cassl.launch.launcher import die_with_parent
from cassl.placement import prompt
from cassl.placement.prompt import Pose2D

KNOWN = {"rand_010", "rand_020"}.__contains__


def test_each_request_is_one_instruction_with_the_pose_or_the_workspace():
    assert "take every object off it" in prompt.question(prompt.CLEAR, [], [])
    assert "home pose" in prompt.question(prompt.RESET, [], [])
    canonical = prompt.question(prompt.PLACE, ["rand_010"], [Pose2D(0.63, 0.0, -math.pi / 4)])
    assert canonical == "Put on the empty table: rand_010 at x 0.63 m, y +0.00 m from base_link, turned -45 deg (NE)."
    anywhere = prompt.question(prompt.PLACE, ["rand_010"], [])
    assert "rand_010 anywhere in x 0.58..0.68 m, y -0.10..+0.10 m from base_link, any orientation" in anywhere


def test_replies_mean_done_another_object_skip_or_ask_again():
    assert prompt.answer(prompt.PLACE, ["rand_010"], "\n", KNOWN) == prompt.Answer(True, "done by the operator",
                                                                                 ("rand_010",))
    other = prompt.answer(prompt.PLACE, ["rand_010"], "rand_020\n", KNOWN)
    assert other == prompt.Answer(True, "the operator put rand_020 instead", ("rand_020",))
    assert prompt.answer(prompt.PLACE, ["rand_010"], "skip", KNOWN).message == "the operator could not place rand_010"
    assert prompt.answer(prompt.RESET, [], "skip", KNOWN).message == "the operator could not clear the table"
    assert prompt.answer(prompt.RESET, [], "", KNOWN) == prompt.Answer(True, "done by the operator", ())
    assert prompt.answer(prompt.PLACE, ["rand_010"], "a mug", KNOWN) is None  # not an object id: asked again
    assert not prompt.answer(prompt.PLACE, ["rand_010"], None, KNOWN).success  # the console closed
    assert "judge: sensed" in prompt.handles(prompt.PLACE, [])
    assert prompt.handles(prompt.PLACE, ["rand_010"]) == prompt.handles(prompt.RESET, []) == ""


def test_cassl_placement_answers_from_its_console_and_keeps_serving(ros_env, ros_node, spin_until):
    pytest.importorskip("rclpy")
    from geometry_msgs.msg import Pose

    from cassl_msgs.srv import SceneCommand

    process = subprocess.Popen([sys.executable, "-m", "cassl.cli", "placement"], env=ros_env, stdin=subprocess.PIPE,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               start_new_session=True, preexec_fn=die_with_parent)
    client = ros_node.create_client(SceneCommand, "/placement")
    try:
        assert client.wait_for_service(timeout_sec=30)

        def ask(reply: str | None, **request):
            future = client.call_async(SceneCommand.Request(**request))
            if reply is not None:
                process.stdin.write(reply)
                process.stdin.flush()
            assert spin_until(ros_node, future.done, 20)
            return future.result()

        pose = Pose()
        pose.position.x, pose.orientation.w = 0.63, 1.0
        placed = ask("\n", command=SceneCommand.Request.PLACE, object_ids=["rand_010"], poses=[pose], seed=4)
        assert placed.success and placed.object_ids == ["rand_010"] and placed.poses[0].position.x == 0.63
        assert placed.stamp.sec > 0
        other = ask("a mug\nrand_020\n", command=SceneCommand.Request.PLACE, object_ids=["rand_010"])
        assert other.success and other.object_ids == ["rand_020"] and not other.poses
        cleared = ask("\n", command=SceneCommand.Request.RESET)
        assert cleared.success and not cleared.object_ids
        where = ask(None, command=SceneCommand.Request.PLACE)  # the scene judge's question: refused at once
        assert not where.success and "judge: sensed" in where.message
        bad = ask(None, command=7)
        assert not bad.success and "unknown command 7" in bad.message
        process.stdin.close()
        closed = ask(None, command=SceneCommand.Request.PLACE, object_ids=["rand_010"])
        assert not closed.success and "input is closed" in closed.message
    finally:
        process.send_signal(signal.SIGINT)
        try:
            code = process.wait(30)
        finally:
            if process.poll() is None:
                process.kill()
    output = process.stdout.read()
    assert code == 0, output
    assert "turned +0 deg (N)" in output and "'a mug' is not an object id" in output

"""What splitting the graph across hosts or containers costs: trials a minute in each setup, printed as JSON.

Runs `cassl collect` with a profile whose quasi-random batch has --trials trials (a copy of --profile with
sobol_n set), once per setup:
  one_host   every node on this machine (shared memory and loopback UDP, the default)
  two_hosts  sim_world on one network namespace, the rest on another (cassl.launch.netns: a veth link, so
             camera images and every call cross it as UDP; shared memory only inside each host)
  one_container   every node in one container of the `cassl` image (docker/build.sh)
  two_containers  docker/compose.yaml's robot and learner services
The rate is counted from the orchestrator's progress lines, from the first trial to the last (start-up
excluded); the wall time includes start-up. Needs root for the namespaces, a Docker engine and the image for
the containers (the default setups are those this machine can run).

Usage: python benchmarks/hosts.py --run-dir DIR [--trials 224] [--profile quick] [--setups one_host,...]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import yaml

from cassl.experiment.profile import PROFILE_DIR
from cassl.launch import netns
from cassl.launch.netns import NetnsHosts
from cassl.ros_env import claim_domain_id, ros_environment

GRAPH = PROFILE_DIR.parent / "graphs" / "cassl.yaml"
COMPOSE = Path(__file__).resolve().parents[1] / "docker" / "compose.yaml"
PROGRESS = re.compile(r"^\[orchestrator\] \[INFO\] \[(\d+\.\d+)\].*\((\d+)/\d+ in all\)$", re.M)


def cassl(*args: str) -> list[str]:
    return [sys.executable, "-m", "cassl.cli", *args]


def rate(log: str) -> float | None:
    """Trials a minute from the first progress line to the last."""
    points = [(float(t), int(n)) for t, n in PROGRESS.findall(log)]
    if len(points) < 2 or points[-1][0] <= points[0][0]:
        return None
    return round(60 * (points[-1][1] - points[0][1]) / (points[-1][0] - points[0][0]), 1)


def one_host(profile: Path, out: Path, domain: int, env: dict) -> subprocess.CompletedProcess:
    return subprocess.run(cassl("collect", "--profile", str(profile), "--run-dir", str(out / "run"),
                                "--domain-id", str(domain)), env=env, capture_output=True, text=True)


def two_hosts(profile: Path, out: Path, domain: int, env: dict) -> subprocess.CompletedProcess:
    with NetnsHosts(2, domain, f"bench{os.getpid()}") as hosts:
        robot_ip, learner_ip = hosts.addresses
        robot = subprocess.Popen(hosts.command(0, cassl(
            "launch", str(GRAPH), "--nodes", "sim_world", "--address", robot_ip, "--peers", learner_ip,
            "--domain-id", str(domain), "--run-dir", str(out / "robot"))), env=env,
            stdout=(out / "robot.log").open("w"), stderr=subprocess.STDOUT, start_new_session=True)
        try:
            return subprocess.run(hosts.command(1, cassl(
                "collect", "--profile", str(profile), "--skip-nodes", "sim_world", "--address", learner_ip,
                "--peers", robot_ip, "--domain-id", str(domain), "--run-dir", str(out / "run"))),
                env=env, capture_output=True, text=True)
        finally:
            os.killpg(robot.pid, signal.SIGINT)
            robot.wait(30)


def one_container(profile: Path, out: Path, domain: int, env: dict) -> subprocess.CompletedProcess:
    return subprocess.run(["docker", "run", "--rm", "--shm-size=1g", "-v", f"{profile.parent}:/work/runs", "cassl",
                           "collect", "--profile", f"/work/runs/{profile.name}", "--run-dir",
                           f"/work/runs/{out.name}/run", "--domain-id", str(domain)], capture_output=True, text=True)


def two_containers(profile: Path, out: Path, domain: int, env: dict) -> subprocess.CompletedProcess:
    compose = ["docker", "compose", "-f", str(COMPOSE)]
    env = dict(env, CASSL_RUNS=str(profile.parent), ROS_DOMAIN_ID=str(domain), CASSL_PROFILE=out.name)
    subprocess.run([*compose, "up", "-d", "robot"], env=env, check=True, capture_output=True)
    try:
        return subprocess.run([*compose, "run", "--rm", "--no-deps", "learner", "collect", "--profile",
                               f"/work/runs/{profile.name}", "--skip-nodes", "sim_world", "--address", "10.232.0.3",
                               "--peers", "10.232.0.2", "--domain-id", str(domain), "--run-dir",
                               f"/work/runs/{out.name}/run"], env=env, capture_output=True, text=True)
    finally:
        subprocess.run([*compose, "down"], env=env, capture_output=True)


def docker_ready() -> bool:
    return subprocess.run(["docker", "image", "inspect", "cassl"], capture_output=True).returncode == 0


SETUPS = {"one_host": one_host, "two_hosts": two_hosts, "one_container": one_container,
          "two_containers": two_containers}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run-dir", type=Path, required=True)
    parser.add_argument("--trials", type=int, default=224)
    parser.add_argument("--profile", default="quick")
    parser.add_argument("--setups", help="comma-separated (default: every setup this machine can run)")
    args = parser.parse_args()
    setups = args.setups.split(",") if args.setups else [
        name for name in SETUPS if (netns.available() is None or "hosts" not in name)
        and (docker_ready() or "container" not in name)]
    profile = yaml.safe_load((PROFILE_DIR / f"{args.profile}.yaml").read_text())
    profile["name"] = f"hosts-{args.profile}"
    profile["sensitivity"]["sobol_n"] = math.ceil(args.trials / 14)
    args.run_dir.mkdir(parents=True, exist_ok=True)
    profile_path = args.run_dir / "hosts_profile.yaml"
    profile_path.write_text(yaml.safe_dump(profile))
    results = {}
    for name in setups:
        out = args.run_dir / name
        domain, lock = claim_domain_id()
        start = time.monotonic()
        try:
            env = ros_environment(domain, "LOCALHOST", out / "ros_logs")
            done = SETUPS[name](profile_path, out.resolve(), domain, env)
        finally:
            lock.close()
        out.mkdir(parents=True, exist_ok=True)
        (out / "collect.log").write_text(done.stdout + done.stderr)
        results[name] = {"exit_code": done.returncode, "wall_s": round(time.monotonic() - start, 1),
                         "trials_per_min": rate(done.stdout)}
    print(json.dumps({"trials": 14 * profile["sensitivity"]["sobol_n"], "profile": args.profile,
                      "load": os.getloadavg(), "setups": results}, indent=2))


if __name__ == "__main__":
    main()

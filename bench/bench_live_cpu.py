"""CPU of each process of a running launch: which node takes the cores in a live (rtf 1) mission with the GUI.

    python3 bench/bench_live_cpu.py ROSLAUNCH_PID [--window 30] [--skip 15]

Waits ``--skip`` seconds (the start), then reads every descendant's CPU time (utime + stime from
/proc/PID/stat) at the start and the end of a ``--window`` of wall time, and prints each process's share of
one core over it (100 % = one core busy), named by its ROS node name (``__name:=``) or its executable, the
simulator's PyBullet viewer child as ``viewer``. Under load, the shares are what each process got, not what it
asked: compare runs on a machine loaded alike.
"""
import argparse
import os
import time

TICK = os.sysconf('SC_CLK_TCK')


def children(pid):
    """The pids of every descendant of ``pid``."""
    found, todo = [], [pid]
    while todo:
        parent = todo.pop()
        try:
            with open(f'/proc/{parent}/task/{parent}/children') as stream:
                kids = [int(k) for k in stream.read().split()]
        except OSError:
            kids = []
        found += kids
        todo += kids
    return found


def name(pid):
    """A short name: the node's __name:=, 'viewer' for the GUI child, else the executable's base name."""
    try:
        with open(f'/proc/{pid}/cmdline', 'rb') as stream:
            words = [w.decode(errors='replace') for w in stream.read().split(b'\0') if w]
    except OSError:
        return '?'
    for word in words:
        if word.startswith('__name:='):
            return word.split(':=', 1)[1]
    if 'quad_control.sim.viewer' in words:
        return 'viewer'
    exe = [w for w in words if not w.startswith('-')]
    if len(exe) > 1 and os.path.basename(exe[0]).startswith('python'):
        return os.path.basename(exe[1])
    return os.path.basename(exe[0]) if exe else '?'


def cpu_seconds(pid):
    try:
        with open(f'/proc/{pid}/stat') as stream:
            fields = stream.read().rsplit(')', 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / TICK  # utime, stime


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('pid', type=int, help='the roslaunch (or launch_checked) process')
    parser.add_argument('--window', type=float, default=30.0, help='measured wall time [s]')
    parser.add_argument('--skip', type=float, default=15.0, help='wall time [s] to let the launch start')
    args = parser.parse_args()
    time.sleep(args.skip)
    pids = [args.pid, *children(args.pid)]
    start = {p: cpu_seconds(p) for p in pids}
    t0 = time.monotonic()
    time.sleep(args.window)
    wall = time.monotonic() - t0
    rows = []
    for pid in pids:
        end = cpu_seconds(pid)
        if start[pid] is not None and end is not None:
            rows.append((100.0 * (end - start[pid]) / wall, name(pid), pid))
    with open('/proc/loadavg') as stream:
        load = stream.read().split()[0]
    print(f'CPU over {wall:.1f} s wall (100 % = one core), load {load}:')
    for share, label, pid in sorted(rows, reverse=True):
        print(f'  {label:24s} {pid:8d} {share:6.1f} %')
    print(f'  {"total":24s} {"":8s} {sum(r[0] for r in rows):6.1f} %')


if __name__ == '__main__':
    main()

#!/usr/bin/env python3
"""MAVProxy as the ground station of a vehicle on DEVICE, headless; prints a JSON summary.

    mavproxy_gcs.py DEVICE STATE_DIR [SECONDS]

Runs `mavproxy.py --master=DEVICE --baudrate 115200 --non-interactive` with the commands
`param fetch` and `servo set 9 1500`, reads what MAVProxy prints until it has the parameters
and the servo command's answer and at least SECONDS (default 7: MAVProxy reports batteries
every 5 s) have passed, stops it with SIGINT, and reads its telemetry log (STATE_DIR/mav.tlog,
every message received and sent with its time) and saved parameters (STATE_DIR/mav.parm).

Output: {"received": n | null, "received_ftp": bool, "servo_ack": text | null, "lines": [...],
"saved": [names in mav.parm], "params": {name: value of the PARAM_VALUEs received}, "tlog": {"ftp_requests", "ftp_naks", "first_ftp_s", "first_nak_s",
"param_request_list_s", "first_param_value_s", "param_values", "battery_status",
"battery_faults", "battery_ids", "servo9_after_ack"}, "exit": code}
"""
import json
import os
import re
import select
import signal
import subprocess
import sys
import time


def main():
    device, state = sys.argv[1], sys.argv[2]
    seconds = float(sys.argv[3]) if len(sys.argv) > 3 else 7.0
    mavproxy = os.path.join(os.path.dirname(sys.executable), "mavproxy.py")
    cmd = [sys.executable, "-u", mavproxy, f"--master={device}", "--baudrate", "115200",
           "--non-interactive", "--cmd", "param fetch; servo set 9 1500",
           f"--state-basedir={state}"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         stdin=subprocess.DEVNULL)
    out = {"received": None, "received_ftp": False, "servo_ack": None, "lines": []}
    start = time.time()
    buf = b""
    while time.time() - start < 60:
        done = out["received"] is not None and out["servo_ack"] is not None
        if done and time.time() - start >= seconds:
            break
        r, _, _ = select.select([p.stdout], [], [], 0.2)
        if not r:
            if p.poll() is not None:
                break
            continue
        chunk = os.read(p.stdout.fileno(), 4096)
        if not chunk:
            break
        buf += chunk
        while b"\n" in buf:
            line, buf = buf.split(b"\n", 1)
            text = line.decode("utf-8", "replace").rstrip("\r")
            out["lines"].append(text)
            m = re.search(r"Received (\d+) parameters( \(ftp\))?", text)
            if m:
                out["received"] = int(m.group(1))
                out["received_ftp"] = m.group(2) is not None
            if "COMMAND_ACK: DO_SET_SERVO" in text:
                out["servo_ack"] = text.split("DO_SET_SERVO:", 1)[1].strip()
    p.send_signal(signal.SIGINT)
    try:
        p.wait(timeout=10)
    except subprocess.TimeoutExpired:
        p.kill()
        p.wait()
    out["exit"] = p.returncode

    saved = []
    parm = os.path.join(state, "mav.parm")
    if os.path.exists(parm):
        saved = [line.split()[0] for line in open(parm) if line.split()]
    out["saved"] = saved
    params = {}

    from pymavlink import mavutil
    t = {"ftp_requests": 0, "ftp_naks": 0, "first_ftp_s": None, "first_nak_s": None,
         "param_request_list_s": None, "first_param_value_s": None, "param_values": 0,
         "battery_status": 0, "battery_faults": 0, "battery_ids": [], "servo9_after_ack": None}
    log = mavutil.mavlink_connection(os.path.join(state, "mav.tlog"), dialect="ardupilotmega")
    acked = False
    t0 = None
    while True:
        m = log.recv_match()
        if m is None:
            break
        ts = getattr(m, "_timestamp", 0.0)
        if t0 is None:
            t0 = ts
        rel = ts - t0
        kind = m.get_type()
        ours = m.get_srcSystem() == 255
        if kind == "FILE_TRANSFER_PROTOCOL":
            op = m.payload[3]
            if ours:
                t["ftp_requests"] += 1
                if t["first_ftp_s"] is None:
                    t["first_ftp_s"] = rel
            elif op == 129:
                t["ftp_naks"] += 1
                if t["first_nak_s"] is None:
                    t["first_nak_s"] = rel
        elif kind == "PARAM_REQUEST_LIST" and ours and t["param_request_list_s"] is None:
            t["param_request_list_s"] = rel
        elif kind == "PARAM_VALUE" and not ours:
            params[m.param_id] = m.param_value
            t["param_values"] += 1
            if t["first_param_value_s"] is None:
                t["first_param_value_s"] = rel
        elif kind == "BATTERY_STATUS":
            t["battery_status"] += 1
            if m.fault_bitmask != 0:
                t["battery_faults"] += 1
            if m.id not in t["battery_ids"]:
                t["battery_ids"].append(m.id)
        elif kind == "COMMAND_ACK" and m.command == 183:
            acked = True
        elif kind == "SERVO_OUTPUT_RAW" and acked:
            t["servo9_after_ack"] = m.servo9_raw
    out["tlog"] = t
    out["params"] = params
    print(json.dumps(out))


if __name__ == "__main__":
    main()

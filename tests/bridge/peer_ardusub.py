#!/usr/bin/env python3
"""An independent MAVLink peer for the bridge's tests: pymavlink playing an ArduSub-like
vehicle on a serial device (a socat pty).

    peer_ardusub.py DEVICE DURATION_S

For DURATION_S seconds it sends, as system 1 component 1 in MAVLink 2: HEARTBEAT
(MAV_TYPE_SUBMARINE, ArduPilot) 1 Hz, ATTITUDE 20 Hz, SCALED_PRESSURE2 10 Hz, BATTERY_STATUS
id 1 10 Hz, SERVO_OUTPUT_RAW 5 Hz, NAMED_VALUE_FLOAT PUMP_I 2 Hz, SYS_STATUS 1 Hz (which the
bridge records raw only) and one STATUSTEXT; it answers COMMAND_LONG DO_SET_SERVO with
COMMAND_ACK (result_param2 0, as ArduSub does) and applies the servo value. Then it prints a
JSON object: the number of messages it sent of each type, the commands it received.
"""
import json
import os
import sys
import termios
import time
import tty

os.environ["MAVLINK20"] = "1"
from pymavlink.dialects.v20 import ardupilotmega as mav  # noqa: E402


class Port:
    """The device as a file for pymavlink's MAVLink class (no pyserial needed)."""

    def __init__(self, path):
        self.fd = os.open(path, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
        tty.setraw(self.fd, termios.TCSANOW)

    def write(self, data):
        view = memoryview(bytes(data))
        while view:
            try:
                n = os.write(self.fd, view)
                view = view[n:]
            except BlockingIOError:
                time.sleep(0.001)

    def read(self):
        try:
            return os.read(self.fd, 4096)
        except BlockingIOError:
            return b""


def main():
    device, duration = sys.argv[1], float(sys.argv[2])
    port = Port(device)
    m = mav.MAVLink(port, srcSystem=1, srcComponent=1)
    m.robust_parsing = True
    sent = {}
    servo = {9: 1100, 10: 1100, 11: 1100, 12: 1100}
    commands = []

    def send(name, msg):
        m.send(msg)
        sent[name] = sent.get(name, 0) + 1

    periods = {"HEARTBEAT": 1.0, "ATTITUDE": 0.05, "SCALED_PRESSURE2": 0.1,
               "BATTERY_STATUS": 0.1, "SERVO_OUTPUT_RAW": 0.2, "NAMED_VALUE_FLOAT": 0.5,
               "SYS_STATUS": 1.0}
    t0 = time.monotonic()
    due = {k: t0 for k in periods}
    text_sent = False
    while True:
        now = time.monotonic()
        t = now - t0
        if t >= duration:
            break
        ms = int(t * 1000)
        for name, period in periods.items():
            if now < due[name]:
                continue
            due[name] += period
            if name == "HEARTBEAT":
                send(name, m.heartbeat_encode(mav.MAV_TYPE_SUBMARINE, mav.MAV_AUTOPILOT_ARDUPILOTMEGA,
                                              mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 19,
                                              mav.MAV_STATE_ACTIVE))
            elif name == "ATTITUDE":
                send(name, m.attitude_encode(ms, 0.0, -0.05 + 0.001 * t, 0.0, 0.0, 0.001, 0.0))
            elif name == "SCALED_PRESSURE2":
                send(name, m.scaled_pressure2_encode(ms, 1013.25 + 98.1 * (1.0 + 0.01 * t), 0.0, 1500))
            elif name == "BATTERY_STATUS":
                volts = [11100] + [65535] * 9
                amps = 120 if servo[9] > 1150 else 0
                send(name, m.battery_status_encode(1, mav.MAV_BATTERY_FUNCTION_ALL,
                                                   mav.MAV_BATTERY_TYPE_LIPO, 32767, volts, amps,
                                                   -1, -1, -1))
            elif name == "SERVO_OUTPUT_RAW":
                send(name, m.servo_output_raw_encode(ms * 1000, 0, *([0] * 8), servo[9], servo[10],
                                                     servo[11], servo[12], 0, 0, 0, 0))
            elif name == "NAMED_VALUE_FLOAT":
                send(name, m.named_value_float_encode(ms, b"PUMP_I", 1.2 if servo[9] > 1150 else 0.0))
            elif name == "SYS_STATUS":
                send(name, m.sys_status_encode(0, 0, 0, 500, 11100, -1, -1, 0, 0, 0, 0, 0, 0))
        if not text_sent and t > 0.2:
            send("STATUSTEXT", m.statustext_encode(mav.MAV_SEVERITY_INFO, b"ArduSub peer ready"))
            text_sent = True
        for msg in m.parse_buffer(port.read()) or []:
            if msg.get_type() == "COMMAND_LONG" and msg.command == mav.MAV_CMD_DO_SET_SERVO:
                n, pwm = int(msg.param1), int(msg.param2)
                servo[n] = pwm
                commands.append([n, pwm])
                send("COMMAND_ACK", m.command_ack_encode(msg.command, mav.MAV_RESULT_ACCEPTED))
        time.sleep(0.005)
    print(json.dumps({"sent": sent, "commands": commands}))
    sys.stdout.flush()


if __name__ == "__main__":
    main()

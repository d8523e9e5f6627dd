-- The VBS's GCS failsafe for ArduSub (the pool vehicle; bridge/README.md, "ArduSub SITL flying
-- the VBS vehicle"). ArduSub's own GCS failsafe never touches an output a DO_SET_SERVO set: a
-- pump switched on by `vbs-bridge record` keeps running when the laptop goes away, to the
-- stall against a full tank. This script does what the virtual prototype does: once the
-- ground station's heartbeat has been missing for FS_GCS_TIMEOUT seconds (and one had come),
-- outputs 9-12 go to 1100 us (pump or pumps off, selector aft, vents closed) and a warning
-- says so; nothing is driven again until a command comes (the recorder's plan goes on with
-- its next one).
--
-- Install: copy to the autopilot's APM/scripts/ (SITL: ./scripts/ in its working folder),
-- set SCR_ENABLE 1 and reboot. Outputs and off value as in data/demo_platform.toml's map.

local OUTPUTS = {9, 10, 11, 12}
local OFF_US = 1100
local PERIOD_MS = 100
local MAV_SEVERITY_WARNING = 4
local MAV_SEVERITY_INFO = 6

local tripped = false

local function update()
  if gcs:last_seen():toint() == 0 then
    return update, PERIOD_MS -- no ground station yet: nothing to lose
  end
  local silent_ms = (millis() - gcs:last_seen()):toint()
  local limit_ms = math.floor((param:get('FS_GCS_TIMEOUT') or 3) * 1000)
  if silent_ms > limit_ms then
    if not tripped then
      for _, servo in ipairs(OUTPUTS) do
        SRV_Channels:set_output_pwm_chan(servo - 1, OFF_US)
      end
      gcs:send_text(MAV_SEVERITY_WARNING, string.format(
        'VBS failsafe: no GCS for %.1f s: pump off, vents closed', silent_ms / 1000))
      tripped = true
    end
  elseif tripped then
    gcs:send_text(MAV_SEVERITY_INFO, 'VBS failsafe cleared')
    tripped = false
  end
  return update, PERIOD_MS
end

return update, PERIOD_MS

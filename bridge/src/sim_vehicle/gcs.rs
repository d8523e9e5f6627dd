//! What a ground station asks of the virtual vehicle besides DO_SET_SERVO, answered as
//! ArduSub answers it: the parameter protocol (PARAM_REQUEST_LIST, PARAM_REQUEST_READ,
//! PARAM_SET, each answered with PARAM_VALUE and its index and count; a refused PARAM_SET
//! with the unchanged value and a STATUSTEXT saying why), MAVFTP answered with a NAK (this
//! vehicle has no file system, so a ground station falls back to the parameter protocol at
//! once), and AUTOPILOT_VERSION on request.

use super::VirtualVehicle;
use super::params::Kind;
use crate::decode::param_name;
use mavlink::dialects::ardupilotmega::{
    AUTOPILOT_VERSION_DATA, FILE_TRANSFER_PROTOCOL_DATA, MavMessage, MavParamType,
    MavProtocolCapability, MavSeverity, PARAM_REQUEST_READ_DATA, PARAM_SET_DATA, PARAM_VALUE_DATA,
};
use vbs_model::params::{Key, ParamKey};

/// MAVFTP opcode of a negative answer.
pub const FTP_NAK: u8 = 129;
/// MAVFTP error: the command is not known (this vehicle has no MAVFTP server).
pub const FTP_ERR_UNKNOWN_COMMAND: u8 = 7;

impl VirtualVehicle {
    fn param_value(&self, i: usize) -> MavMessage {
        let q = &self.params.params[i];
        MavMessage::PARAM_VALUE(PARAM_VALUE_DATA {
            param_value: q.value,
            param_count: self.params.params.len() as u16,
            param_index: i as u16,
            param_id: q.name.as_str().into(),
            param_type: match q.kind {
                Kind::Model { .. } => MavParamType::MAV_PARAM_TYPE_REAL32,
                Kind::ServoFunction(_) => MavParamType::MAV_PARAM_TYPE_INT16,
                Kind::BattMonitor(_) => MavParamType::MAV_PARAM_TYPE_INT8,
                Kind::BattCapacity(_) => MavParamType::MAV_PARAM_TYPE_INT32,
            },
        })
    }

    /// PARAM_REQUEST_LIST: every parameter, in index order.
    pub(super) fn on_param_request_list(&mut self) {
        for i in 0..self.params.params.len() {
            let m = self.param_value(i);
            self.send(&m);
        }
    }

    /// PARAM_REQUEST_READ: by index, or by name when the index is -1; a parameter this
    /// vehicle does not have is not answered (as ArduSub).
    pub(super) fn on_param_request_read(&mut self, r: &PARAM_REQUEST_READ_DATA) {
        let i = if r.param_index >= 0 {
            Some(r.param_index as usize).filter(|&i| i < self.params.params.len())
        } else {
            self.params.find(&param_name(r.param_id.as_ref()))
        };
        if let Some(i) = i {
            let m = self.param_value(i);
            self.send(&m);
        }
    }

    /// PARAM_SET: a writable parameter takes the value (and it takes effect at once); a
    /// refused one answers with its unchanged value and a STATUSTEXT naming it and why.
    pub(super) fn on_param_set(
        &mut self,
        t: f64,
        s: &PARAM_SET_DATA,
    ) -> Result<(), super::SimVehicleError> {
        let name = param_name(s.param_id.as_ref());
        let Some(i) = self.params.find(&name) else {
            return Ok(()); // not ours: ArduSub says nothing either
        };
        if let Some(why) = self.params.refusal(i, s.param_value) {
            self.stats.params_refused += 1;
            self.text(
                MavSeverity::MAV_SEVERITY_WARNING,
                &format!("Param write denied ({name}): {why}"),
            );
        } else {
            self.params.params[i].value = s.param_value;
            self.stats.params_set += 1;
            if let Kind::Model { key, .. } = &self.params.params[i].kind {
                let v = f64::from(s.param_value);
                match key {
                    ParamKey::Table(Key::SupplyVoltage) => self.model.link.supply_v = v,
                    ParamKey::Table(Key::VentRatioMax) => self.model.link.vent_ratio_max = v,
                    _ => {}
                }
                // The outputs' physical meaning changed: the model's inputs now.
                self.apply(t)?;
            }
        }
        let m = self.param_value(i);
        self.send(&m);
        Ok(())
    }

    /// FILE_TRANSFER_PROTOCOL: a NAK (unknown command) for any request, so that a ground
    /// station asking for `@PARAM/param.pck` uses the parameter protocol instead.
    pub(super) fn on_ftp(&mut self, f: &FILE_TRANSFER_PROTOCOL_DATA, sys: u8, comp: u8) {
        let req = &f.payload;
        let seq = u16::from_le_bytes([req[0], req[1]]).wrapping_add(1);
        let mut payload = [0u8; 251];
        payload[0..2].copy_from_slice(&seq.to_le_bytes());
        payload[2] = req[2]; // session
        payload[3] = FTP_NAK;
        payload[4] = 1; // size: one error byte
        payload[5] = req[3]; // the request's opcode
        payload[12] = FTP_ERR_UNKNOWN_COMMAND;
        self.stats.ftp_naks += 1;
        self.send(&MavMessage::FILE_TRANSFER_PROTOCOL(
            FILE_TRANSFER_PROTOCOL_DATA {
                target_network: 0,
                target_system: sys,
                target_component: comp,
                payload,
            },
        ));
    }

    /// AUTOPILOT_VERSION: MAVLink 2 and C-cast parameter values; no MAVFTP; the version of
    /// this program as the flight software's.
    pub(super) fn send_autopilot_version(&mut self) {
        let v = |s: &str| s.parse::<u32>().unwrap_or(0) & 0xFF;
        let mut parts = env!("CARGO_PKG_VERSION").split('.');
        let (major, minor, patch) = (
            v(parts.next().unwrap_or("0")),
            v(parts.next().unwrap_or("0")),
            v(parts.next().unwrap_or("0")),
        );
        let mut custom = [0u8; 8];
        custom[..6].copy_from_slice(b"vbs-vp");
        self.send(&MavMessage::AUTOPILOT_VERSION(AUTOPILOT_VERSION_DATA {
            capabilities: MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MAVLINK2
                | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST,
            uid: 0,
            // major.minor.patch and the release type (0: development).
            flight_sw_version: (major << 24) | (minor << 16) | (patch << 8),
            middleware_sw_version: 0,
            os_sw_version: 0,
            board_version: 0,
            vendor_id: 0,
            product_id: 0,
            flight_custom_version: custom,
            middleware_custom_version: [0; 8],
            os_custom_version: [0; 8],
            uid2: [0; 18],
        }));
    }
}

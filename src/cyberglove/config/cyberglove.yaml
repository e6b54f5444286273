# cyberglove node: glove joint states from a cyberglove_server over the bridge protocol (docs/cyberglove.md).
source: bridge            # bridge (a cyberglove_server) | serial (a glove on this computer's serial port)
host: 10.0.1.120          # the glove laptop in the lab
port: 5050
port_file: ''             # read the port from this file (a server started with --port 0 --port-file)
duration: 0.0             # [s] experiment time sent with connect; 0 streams until shutdown
prefix: /cyberglove       # topics <prefix>/raw/joint_states and <prefix>/calibrated/joint_states
frame_id: cyberglove
expected_rate: 25.0       # [Hz] the server's rate; diagnostics warn below 80 % of it
stale_timeout: 0.5        # [s] no sample for this long makes the stream stale
sample_error_window: 10.0 # [s] glove sample errors keep the diagnostics at WARN this long after the
                          # last one, and are logged at most once per this period, with their count
receive_timeout: 3.0      # [s] silence (no record, no heartbeat) that counts as a lost server
retry_max: 5.0            # [s] longest wait between reconnection attempts
diagnostics_period: 1.0   # [s]
# source: serial only
serial_port: ''
baud_rate: 115200
glove_rate: 100.0         # [Hz]
glove_mode: stream        # stream (S) | poll (G)
status_byte: true
calibration: ''           # sr_cyberglove .cal/.xml or gain/offset .json

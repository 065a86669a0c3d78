# The default simulated Minoru stereo webcam (docs/architecture.md §7; thesis §4: FIRES V2 used a Minoru with
# two 640×480 sensors). Read by fires-camera-capture (source: synthetic), `calibrate --synthetic`
# and fires::vision::Rig. Frames: world = the left camera (x right, y down, z forward), metres.
rig: minoru-sim
description: two parallel 640x480 8-bit cameras, 60 mm baseline, 60° HFOV, mild barrel distortion
kind: images          # images: the cameras deliver frames (CameraFrame); wiimote: blobs on board
fps: 30               # the thesis streamed 15 Hz; latency benchmarks run this rig at 100–120 Hz (--set)

cameras:
  - name: left
    width: 640
    height: 480
    hfov_deg: 60                       # fx = fy = 320 / tan(30°) = 554.26 px; cx, cy = 319.5, 239.5
    distortion: [-0.05, 0, 0, 0, 0]    # OpenCV k1 k2 p1 p2 k3
    position: [0, 0, 0]                # optical centre in the world, m (this camera is the world)
    exposure_offset_frames: 0          # exposure start relative to the frame clock, in frames
    seed: 1                            # noise generator seed
  - name: right
    width: 640
    height: 480
    hfov_deg: 60
    distortion: [-0.05, 0, 0, 0, 0]
    position: [0.060, 0, 0]            # 60 mm baseline along +x, parallel axes (rotation: identity)
    exposure_offset_frames: 0.3        # unsynchronised cameras (§4.1.3): up to half a frame
    seed: 2

sensor:
  bit_depth: 8
  background_dn: 10        # black level + ambient IR, DN (no shot noise)
  read_noise_dn: 2         # Gaussian read noise σ, DN
  electrons_per_dn: 10     # shot noise on the signal: variance = signal / 10 DN² (≈ 2550 e⁻ full scale)
  exposure_s: 0.004        # exposure time; ground truth is at the exposure mid-point

spot:                      # an IR LED facing the camera
  sigma_px: 1.2            # Gaussian σ at ref_depth_m, falls as 1/depth
  ref_depth_m: 0.5
  flux_dn: 2000            # integrated signal at 0.5 m (peak ≈ 2000 / (2π·1.2²) ≈ 221 DN above background), falls as 1/range²

# The simulated Wiimote stereo pair of FIRES V1 (docs/architecture.md §7; thesis §4 and §7.1): each Wiimote's
# 128×96 IR sensor tracks up to 4 blobs on board and reports them on a 1024×768 grid at 100 Hz.
# Intrinsics are given on the 1024×768 report grid; the sensor is that grid divided by 8.
rig: wiimote-sim
description: two parallel Wiimote IR cameras, 200 mm baseline, 45° HFOV, on-board 4-blob tracking
kind: wiimote
fps: 100

cameras:
  - name: left
    width: 1024
    height: 768
    hfov_deg: 45                  # fx = fy = 512 / tan(22.5°) = 1236.1 report px (154.5 sensor px)
    position: [0, 0, 0]
    exposure_offset_frames: 0
    seed: 11
  - name: right
    width: 1024
    height: 768
    hfov_deg: 45
    position: [0.200, 0, 0]
    exposure_offset_frames: 0.3   # two independent Bluetooth devices: not synchronised
    seed: 12

sensor:                  # the 128×96 sensor
  bit_depth: 8
  background_dn: 5
  read_noise_dn: 2
  electrons_per_dn: 10
  exposure_s: 0.002

spot:                    # same angular size as the Minoru spot (2.2 mrad σ at 0.5 m), on the report grid
  sigma_px: 2.7          # = 0.34 sensor px: an LED covers 1–4 sensor pixels
  ref_depth_m: 0.5
  flux_dn: 4000          # integrated sensor signal at 0.5 m: saturates up close; at 2 m (250 DN) an LED
                         # on a pixel corner still puts 62 DN in each of 4 pixels, above the threshold

wiimote:
  sensor_width: 128
  sensor_height: 96
  max_blobs: 4
  threshold_dn: 40       # on-board threshold above the black level
  max_size: 15           # extended-mode size field is 4 bits

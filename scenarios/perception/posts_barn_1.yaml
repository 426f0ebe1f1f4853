name: posts_barn_1
description: 199 seeded posts (seed 1) in a 20 m x 8 m field
bounds:
  x:
  - -3.0
  - 27.0
  y:
  - -8.0
  - 8.0
start:
  x: 0.0
  y: 0.0
  yaw: 0.0
goal:
  x: 24.0
  y: 0.0
  yaw: 0.0
obstacles:
- x: 12.236
  y: 3.604
  radius: 0.057
- x: 20.973
  y: -1.505
  radius: 0.071
- x: 18.554
  y: -0.726
  radius: 0.077
- x: 2.551
  y: 2.028
  radius: 0.077
- x: 8.595
  y: 2.307
  radius: 0.065
- x: 11.07
  y: -2.928
  radius: 0.07
- x: 6.069
  y: -1.901
  radius: 0.088
- x: 7.608
  y: -0.118
  radius: 0.099
- x: 21.233
  y: 1.798
  radius: 0.077
- x: 7.538
  y: -2.715
  radius: 0.098
- x: 12.321
  y: -3.073
  radius: 0.081
- x: 17.534
  y: 0.904
  radius: 0.096
- x: 2.792
  y: 0.229
  radius: 0.073
- x: 3.247
  y: 1.131
  radius: 0.093
- x: 13.859
  y: -1.919
  radius: 0.092
- x: 12.19
  y: 0.087
  radius: 0.088
- x: 4.958
  y: 2.557
  radius: 0.084
- x: 17.742
  y: -2.467
  radius: 0.09
- x: 5.826
  y: -3.348
  radius: 0.093
- x: 19.226
  y: 3.012
  radius: 0.074
- x: 7.481
  y: -3.943
  radius: 0.082
- x: 16.398
  y: 2.685
  radius: 0.064
- x: 6.304
  y: 1.115
  radius: 0.09
- x: 21.273
  y: -2.796
  radius: 0.074
- x: 19.894
  y: -0.618
  radius: 0.079
- x: 6.911
  y: 2.148
  radius: 0.061
- x: 18.625
  y: -3.498
  radius: 0.091
- x: 5.29
  y: -0.999
  radius: 0.066
- x: 15.827
  y: -2.571
  radius: 0.07
- x: 2.116
  y: -1.9
  radius: 0.071
- x: 4.118
  y: 1.065
  radius: 0.069
- x: 16.506
  y: 1.231
  radius: 0.072
- x: 19.346
  y: 1.057
  radius: 0.091
- x: 8.836
  y: 0.349
  radius: 0.06
- x: 21.923
  y: -2.054
  radius: 0.063
- x: 3.464
  y: -1.938
  radius: 0.088
- x: 10.418
  y: 1.32
  radius: 0.073
- x: 13.73
  y: 2.717
  radius: 0.086
- x: 9.3
  y: -0.413
  radius: 0.068
- x: 4.195
  y: -2.374
  radius: 0.064
- x: 8.283
  y: -1.496
  radius: 0.079
- x: 15.793
  y: 0.003
  radius: 0.054
- x: 11.769
  y: -2.297
  radius: 0.057
- x: 12.121
  y: 2.281
  radius: 0.065
- x: 21.299
  y: -0.787
  radius: 0.065
- x: 14.505
  y: 1.549
  radius: 0.076
- x: 6.024
  y: 3.906
  radius: 0.088
- x: 9.196
  y: 1.132
  radius: 0.069
- x: 16.964
  y: -0.458
  radius: 0.06
- x: 20.1
  y: -3.865
  radius: 0.065
- x: 10.936
  y: -1.025
  radius: 0.074
- x: 9.755
  y: 2.333
  radius: 0.08
- x: 19.225
  y: 1.859
  radius: 0.08
- x: 7.752
  y: 2.262
  radius: 0.063
- x: 3.504
  y: 3.703
  radius: 0.077
- x: 2.678
  y: -2.506
  radius: 0.084
- x: 13.411
  y: -2.732
  radius: 0.098
- x: 5.087
  y: 0.082
  radius: 0.057
- x: 16.347
  y: -1.789
  radius: 0.057
- x: 4.362
  y: -1.118
  radius: 0.055
- x: 15.013
  y: 0.852
  radius: 0.052
- x: 9.713
  y: -3.841
  radius: 0.054
- x: 6.329
  y: -0.683
  radius: 0.073
- x: 19.69
  y: -1.467
  radius: 0.051
- x: 20.536
  y: 0.979
  radius: 0.056
- x: 4.263
  y: -0.273
  radius: 0.055
- x: 18.148
  y: 2.294
  radius: 0.096
- x: 15.406
  y: 1.543
  radius: 0.058
- x: 2.478
  y: -3.475
  radius: 0.098
- x: 14.914
  y: 3.575
  radius: 0.067
- x: 17.104
  y: -3.477
  radius: 0.058
- x: 3.117
  y: -0.915
  radius: 0.078
- x: 3.306
  y: -3.583
  radius: 0.061
- x: 4.756
  y: 3.87
  radius: 0.05
- x: 7.344
  y: -1.735
  radius: 0.091
- x: 18.625
  y: -2.577
  radius: 0.081
- x: 20.254
  y: 0.121
  radius: 0.065
- x: 14.462
  y: -0.012
  radius: 0.052
- x: 18.255
  y: 3.392
  radius: 0.083
- x: 14.647
  y: -0.951
  radius: 0.084
- x: 20.898
  y: 2.5
  radius: 0.099
- x: 11.532
  y: 1.116
  radius: 0.069
- x: 7.73
  y: 3.577
  radius: 0.098
- x: 14.925
  y: -1.77
  radius: 0.086
- x: 10.023
  y: -1.192
  radius: 0.099
- x: 5.404
  y: 0.91
  radius: 0.052
- x: 7.214
  y: -0.869
  radius: 0.077
- x: 5.158
  y: -1.791
  radius: 0.071
- x: 13.12
  y: 0.589
  radius: 0.057
- x: 5.332
  y: 3.324
  radius: 0.058
- x: 17.144
  y: -1.5
  radius: 0.068
- x: 13.074
  y: 3.408
  radius: 0.05
- x: 5.246
  y: 1.762
  radius: 0.07
- x: 16.283
  y: 3.714
  radius: 0.088
- x: 7.424
  y: 1.013
  radius: 0.09
- x: 12.64
  y: -1.096
  radius: 0.094
- x: 8.402
  y: 1.549
  radius: 0.077
- x: 8.529
  y: 3.558
  radius: 0.098
- x: 21.848
  y: -3.66
  radius: 0.091
- x: 17.768
  y: 0.015
  radius: 0.061
- x: 10.688
  y: 2.967
  radius: 0.069
- x: 6.732
  y: -3.719
  radius: 0.089
- x: 8.952
  y: -3.338
  radius: 0.082
- x: 10.653
  y: -3.97
  radius: 0.061
- x: 10.897
  y: 0.643
  radius: 0.091
- x: 9.354
  y: -1.987
  radius: 0.056
- x: 14.635
  y: 2.558
  radius: 0.097
- x: 10.614
  y: -1.77
  radius: 0.083
- x: 21.87
  y: 3.648
  radius: 0.054
- x: 18.018
  y: -1.338
  radius: 0.067
- x: 15.491
  y: -3.5
  radius: 0.092
- x: 21.035
  y: -0.111
  radius: 0.053
- x: 2.146
  y: -0.516
  radius: 0.064
- x: 4.154
  y: 1.881
  radius: 0.067
- x: 17.171
  y: 1.646
  radius: 0.094
- x: 17.124
  y: 3.376
  radius: 0.071
- x: 12.882
  y: 1.269
  radius: 0.056
- x: 2.22
  y: 1.114
  radius: 0.062
- x: 11.262
  y: -0.154
  radius: 0.066
- x: 18.502
  y: 0.931
  radius: 0.076
- x: 21.742
  y: 0.761
  radius: 0.079
- x: 13.139
  y: 2.149
  radius: 0.064
- x: 9.922
  y: 3.209
  radius: 0.051
- x: 6.859
  y: 3.125
  radius: 0.054
- x: 11.225
  y: 2.392
  radius: 0.083
- x: 10.21
  y: 0.156
  radius: 0.069
- x: 2.418
  y: 3.594
  radius: 0.082
- x: 17.847
  y: -3.828
  radius: 0.052
- x: 20.003
  y: 3.397
  radius: 0.095
- x: 5.028
  y: -3.772
  radius: 0.093
- x: 8.413
  y: -0.303
  radius: 0.068
- x: 19.494
  y: -2.431
  radius: 0.099
- x: 13.975
  y: 0.613
  radius: 0.091
- x: 4.086
  y: -3.515
  radius: 0.066
- x: 13.291
  y: -3.758
  radius: 0.089
- x: 13.446
  y: -0.358
  radius: 0.05
- x: 14.273
  y: -2.671
  radius: 0.097
- x: 6.179
  y: 0.079
  radius: 0.066
- x: 10.038
  y: -3.087
  radius: 0.078
- x: 15.629
  y: -1.204
  radius: 0.099
- x: 8.726
  y: -2.503
  radius: 0.083
- x: 18.863
  y: 0.203
  radius: 0.07
- x: 15.759
  y: 0.798
  radius: 0.082
- x: 10.707
  y: 3.842
  radius: 0.057
- x: 12.883
  y: -2.1
  radius: 0.069
- x: 14.189
  y: 3.331
  radius: 0.079
- x: 20.37
  y: -2.648
  radius: 0.072
- x: 11.406
  y: 3.321
  radius: 0.05
- x: 4.921
  y: -2.657
  radius: 0.098
- x: 2.093
  y: 2.76
  radius: 0.071
- x: 16.601
  y: 0.436
  radius: 0.068
- x: 17.047
  y: -2.726
  radius: 0.05
- x: 11.611
  y: -3.553
  radius: 0.09
- x: 20.86
  y: 3.751
  radius: 0.066
- x: 4.168
  y: 3.01
  radius: 0.08
- x: 15.638
  y: 2.691
  radius: 0.076
- x: 14.596
  y: -3.847
  radius: 0.069
- x: 3.165
  y: 2.535
  radius: 0.078
- x: 6.109
  y: 2.982
  radius: 0.075
- x: 11.863
  y: -0.798
  radius: 0.092
- x: 19.214
  y: 3.844
  radius: 0.07
- x: 17.517
  y: 3.996
  radius: 0.057
- x: 8.315
  y: -3.819
  radius: 0.096
- x: 21.819
  y: 2.443
  radius: 0.052
- x: 3.535
  y: -0.078
  radius: 0.097
- x: 16.39
  y: -3.057
  radius: 0.05
- x: 9.032
  y: -1.221
  radius: 0.09
- x: 19.41
  y: -3.324
  radius: 0.098
- x: 3.512
  y: -2.809
  radius: 0.053
- x: 16.402
  y: -3.873
  radius: 0.075
- x: 18.787
  y: -1.546
  radius: 0.059
- x: 13.598
  y: 1.431
  radius: 0.074
- x: 20.136
  y: 2.366
  radius: 0.06
- x: 9.137
  y: 2.884
  radius: 0.072
- x: 6.36
  y: -2.589
  radius: 0.051
- x: 20.895
  y: -3.609
  radius: 0.057
- x: 6.033
  y: 2.121
  radius: 0.057
- x: 21.985
  y: 1.54
  radius: 0.094
- x: 21.961
  y: -1.216
  radius: 0.074
- x: 6.868
  y: 0.471
  radius: 0.067
- x: 21.881
  y: -0.271
  radius: 0.063
- x: 13.634
  y: -1.055
  radius: 0.059
- x: 6.94
  y: 3.945
  radius: 0.1
- x: 17.413
  y: 2.527
  radius: 0.059
- x: 12.338
  y: -3.931
  radius: 0.055
- x: 9.734
  y: 3.987
  radius: 0.099
- x: 15.043
  y: -2.698
  radius: 0.051
- x: 11.495
  y: -1.525
  radius: 0.059
- x: 13.653
  y: 3.957
  radius: 0.097
- x: 16.204
  y: 1.925
  radius: 0.066
- x: 8.122
  y: 0.69
  radius: 0.065
- x: 15.133
  y: -0.247
  radius: 0.05
- x: 20.33
  y: -1.896
  radius: 0.067
- x: 19.903
  y: 1.569
  radius: 0.054
- x: 16.236
  y: -0.645
  radius: 0.083
- x: 12.215
  y: 0.851
  radius: 0.052
- x: 2.077
  y: 0.404
  radius: 0.05
- x: 12.679
  y: 2.789
  radius: 0.054
- x: 18.063
  y: 1.518
  radius: 0.056
sensing_range: 10.0
time_limit: 106.0
seed: 1
vehicle:
  radius: 0.25
  v_max: 2.0
  omega_max: 3.0
  accel_max: 3.0
  alpha_max: 6.0
perception: scan
scan:
  beams: 720
  fov: 4.71
  range_max: 10.0
  range_noise: 0.01
  rate: 10.0
  mount:
  - 0.1
  - 0.0
  - 0.0
version: 3

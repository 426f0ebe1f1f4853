name: posts_barn_3
description: 211 seeded posts (seed 3) in a 20 m x 8 m field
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
- x: 3.713
  y: -2.106
  radius: 0.09
- x: 13.643
  y: -3.247
  radius: 0.072
- x: 11.581
  y: -2.722
  radius: 0.087
- x: 4.273
  y: -0.87
  radius: 0.076
- x: 10.613
  y: 0.694
  radius: 0.087
- x: 21.125
  y: -1.726
  radius: 0.082
- x: 15.924
  y: -1.658
  radius: 0.05
- x: 19.834
  y: 0.681
  radius: 0.074
- x: 17.466
  y: -3.757
  radius: 0.085
- x: 9.485
  y: -3.273
  radius: 0.083
- x: 20.629
  y: -2.342
  radius: 0.082
- x: 7.963
  y: 1.934
  radius: 0.086
- x: 6.374
  y: 2.639
  radius: 0.083
- x: 15.656
  y: 2.561
  radius: 0.071
- x: 17.174
  y: 3.028
  radius: 0.055
- x: 18.995
  y: -0.849
  radius: 0.074
- x: 4.927
  y: 1.587
  radius: 0.065
- x: 19.423
  y: -1.797
  radius: 0.078
- x: 5.606
  y: 1.975
  radius: 0.088
- x: 13.34
  y: 3.369
  radius: 0.06
- x: 19.018
  y: -2.648
  radius: 0.098
- x: 14.474
  y: 0.855
  radius: 0.099
- x: 17.741
  y: 2.319
  radius: 0.053
- x: 7.935
  y: -0.057
  radius: 0.092
- x: 21.305
  y: 1.665
  radius: 0.061
- x: 12.9
  y: 1.648
  radius: 0.053
- x: 15.391
  y: 1.353
  radius: 0.076
- x: 13.095
  y: -2.415
  radius: 0.075
- x: 4.508
  y: -0.154
  radius: 0.077
- x: 17.482
  y: -0.851
  radius: 0.051
- x: 9.774
  y: -0.956
  radius: 0.095
- x: 20.943
  y: 2.737
  radius: 0.087
- x: 11.639
  y: -1.258
  radius: 0.063
- x: 13.431
  y: -1.457
  radius: 0.081
- x: 9.797
  y: 1.653
  radius: 0.054
- x: 5.379
  y: 0.101
  radius: 0.07
- x: 7.598
  y: -1.282
  radius: 0.061
- x: 21.996
  y: -2.851
  radius: 0.077
- x: 19.624
  y: -3.576
  radius: 0.079
- x: 12.766
  y: -3.928
  radius: 0.053
- x: 10.314
  y: 2.778
  radius: 0.062
- x: 15.383
  y: -0.758
  radius: 0.063
- x: 17.306
  y: -0.038
  radius: 0.089
- x: 2.023
  y: -1.277
  radius: 0.088
- x: 15.723
  y: 0.488
  radius: 0.083
- x: 19.529
  y: 1.468
  radius: 0.077
- x: 11.605
  y: -3.784
  radius: 0.077
- x: 3.556
  y: 2.932
  radius: 0.094
- x: 21.249
  y: -2.915
  radius: 0.056
- x: 19.88
  y: -0.791
  radius: 0.064
- x: 11.743
  y: 1.28
  radius: 0.086
- x: 2.245
  y: 2.487
  radius: 0.072
- x: 5.361
  y: 0.929
  radius: 0.095
- x: 16.263
  y: 1.905
  radius: 0.073
- x: 6.729
  y: -1.871
  radius: 0.06
- x: 14.004
  y: -0.119
  radius: 0.091
- x: 8.535
  y: -2.912
  radius: 0.057
- x: 17.899
  y: 3.673
  radius: 0.076
- x: 9.67
  y: 0.079
  radius: 0.091
- x: 19.354
  y: -0.055
  radius: 0.083
- x: 17.55
  y: 1.093
  radius: 0.087
- x: 21.871
  y: -3.916
  radius: 0.085
- x: 10.548
  y: 3.536
  radius: 0.056
- x: 20.88
  y: -3.634
  radius: 0.097
- x: 10.946
  y: 1.422
  radius: 0.081
- x: 18.127
  y: -2.773
  radius: 0.07
- x: 14.274
  y: -3.77
  radius: 0.092
- x: 10.325
  y: -2.031
  radius: 0.061
- x: 15.018
  y: -3.617
  radius: 0.062
- x: 8.078
  y: -1.932
  radius: 0.087
- x: 6.851
  y: 0.837
  radius: 0.087
- x: 14.671
  y: 2.083
  radius: 0.053
- x: 21.236
  y: 3.665
  radius: 0.071
- x: 12.124
  y: 2.617
  radius: 0.059
- x: 9.409
  y: -2.461
  radius: 0.093
- x: 12.505
  y: 3.824
  radius: 0.076
- x: 3.681
  y: -3.402
  radius: 0.08
- x: 16.654
  y: 1.026
  radius: 0.087
- x: 4.957
  y: -2.337
  radius: 0.086
- x: 13.829
  y: 1.425
  radius: 0.091
- x: 5.637
  y: 2.866
  radius: 0.067
- x: 3.028
  y: -0.962
  radius: 0.052
- x: 9.494
  y: 2.425
  radius: 0.084
- x: 14.249
  y: -1.579
  radius: 0.089
- x: 2.781
  y: -2.5
  radius: 0.089
- x: 5.884
  y: -3.982
  radius: 0.063
- x: 7.264
  y: 3.005
  radius: 0.093
- x: 21.597
  y: -1.044
  radius: 0.076
- x: 5.249
  y: -3.133
  radius: 0.086
- x: 3.206
  y: 0.811
  radius: 0.056
- x: 3.328
  y: 3.993
  radius: 0.059
- x: 21.321
  y: 0.134
  radius: 0.096
- x: 18.436
  y: 0.694
  radius: 0.075
- x: 6.334
  y: -3.149
  radius: 0.09
- x: 19.515
  y: 2.672
  radius: 0.085
- x: 16.915
  y: -2.825
  radius: 0.098
- x: 6.596
  y: -0.007
  radius: 0.054
- x: 10.322
  y: -3.494
  radius: 0.051
- x: 8.653
  y: 3.931
  radius: 0.086
- x: 11.249
  y: 2.815
  radius: 0.091
- x: 7.742
  y: -2.714
  radius: 0.087
- x: 4.713
  y: -3.857
  radius: 0.069
- x: 15.369
  y: 3.569
  radius: 0.075
- x: 18.361
  y: -1.421
  radius: 0.055
- x: 5.691
  y: 3.985
  radius: 0.093
- x: 11.551
  y: 0.19
  radius: 0.054
- x: 9.4
  y: 3.397
  radius: 0.055
- x: 14.882
  y: -2.305
  radius: 0.071
- x: 20.66
  y: 0.674
  radius: 0.05
- x: 8.403
  y: 3.013
  radius: 0.088
- x: 14.607
  y: 2.978
  radius: 0.054
- x: 16.219
  y: -3.952
  radius: 0.093
- x: 14.958
  y: 0.114
  radius: 0.075
- x: 16.762
  y: -0.662
  radius: 0.091
- x: 12.872
  y: 0.554
  radius: 0.084
- x: 19.482
  y: 3.753
  radius: 0.078
- x: 3.175
  y: 2.111
  radius: 0.071
- x: 6.409
  y: -1.219
  radius: 0.055
- x: 5.101
  y: 3.454
  radius: 0.093
- x: 8.751
  y: -3.78
  radius: 0.065
- x: 15.105
  y: -1.478
  radius: 0.096
- x: 19.97
  y: -2.717
  radius: 0.056
- x: 5.587
  y: -1.301
  radius: 0.087
- x: 20.449
  y: -0.336
  radius: 0.06
- x: 2.395
  y: -3.455
  radius: 0.066
- x: 20.252
  y: 3.586
  radius: 0.072
- x: 3.707
  y: -0.333
  radius: 0.095
- x: 8.633
  y: 0.709
  radius: 0.073
- x: 16.731
  y: 3.683
  radius: 0.052
- x: 12.833
  y: -0.383
  radius: 0.088
- x: 3.982
  y: 0.584
  radius: 0.097
- x: 5.904
  y: -2.471
  radius: 0.053
- x: 21.902
  y: 2.888
  radius: 0.057
- x: 18.339
  y: 2.816
  radius: 0.096
- x: 17.312
  y: -1.976
  radius: 0.083
- x: 7.856
  y: 1.054
  radius: 0.079
- x: 12.903
  y: 2.435
  radius: 0.065
- x: 12.274
  y: -3.053
  radius: 0.051
- x: 11.896
  y: -2.031
  radius: 0.064
- x: 2.094
  y: 0.75
  radius: 0.096
- x: 11.129
  y: -0.4
  radius: 0.053
- x: 6.107
  y: 1.351
  radius: 0.075
- x: 18.872
  y: -3.997
  radius: 0.094
- x: 6.96
  y: -3.75
  radius: 0.087
- x: 21.834
  y: 1.031
  radius: 0.097
- x: 2.697
  y: 3.6
  radius: 0.053
- x: 15.961
  y: -3.015
  radius: 0.077
- x: 4.431
  y: 2.184
  radius: 0.092
- x: 18.573
  y: 2.067
  radius: 0.08
- x: 12.039
  y: -0.459
  radius: 0.066
- x: 9.072
  y: 1.415
  radius: 0.083
- x: 21.914
  y: -1.777
  radius: 0.073
- x: 7.138
  y: 1.747
  radius: 0.086
- x: 12.426
  y: -1.179
  radius: 0.062
- x: 7.895
  y: -3.864
  radius: 0.085
- x: 14.325
  y: -2.85
  radius: 0.053
- x: 4.518
  y: -1.608
  radius: 0.095
- x: 7.005
  y: 3.962
  radius: 0.055
- x: 18.724
  y: 3.664
  radius: 0.072
- x: 2.722
  y: -0.075
  radius: 0.051
- x: 4.132
  y: 1.441
  radius: 0.089
- x: 9.124
  y: -1.684
  radius: 0.08
- x: 18.121
  y: -0.335
  radius: 0.052
- x: 16.53
  y: -2.085
  radius: 0.059
- x: 2.792
  y: -1.686
  radius: 0.09
- x: 20.358
  y: 1.765
  radius: 0.072
- x: 4.222
  y: 3.967
  radius: 0.074
- x: 8.613
  y: -0.769
  radius: 0.08
- x: 10.587
  y: -1.108
  radius: 0.051
- x: 13.741
  y: 2.58
  radius: 0.066
- x: 16.449
  y: 3.009
  radius: 0.067
- x: 16.581
  y: 0.24
  radius: 0.066
- x: 21.919
  y: 3.94
  radius: 0.056
- x: 14.597
  y: 3.876
  radius: 0.077
- x: 2.956
  y: -3.99
  radius: 0.06
- x: 20.572
  y: -1.159
  radius: 0.053
- x: 11.291
  y: 3.684
  radius: 0.094
- x: 14.374
  y: -0.786
  radius: 0.058
- x: 10.832
  y: -2.962
  radius: 0.079
- x: 17.25
  y: 1.787
  radius: 0.057
- x: 2.056
  y: -2.07
  radius: 0.078
- x: 2.121
  y: 1.676
  radius: 0.096
- x: 10.685
  y: 2.128
  radius: 0.056
- x: 11.042
  y: -1.855
  radius: 0.067
- x: 5.858
  y: -0.549
  radius: 0.065
- x: 4.315
  y: -2.815
  radius: 0.076
- x: 6.46
  y: 3.462
  radius: 0.063
- x: 7.732
  y: 3.762
  radius: 0.051
- x: 6.025
  y: 0.538
  radius: 0.066
- x: 10.326
  y: -0.378
  radius: 0.068
- x: 7.258
  y: -0.539
  radius: 0.077
- x: 11.501
  y: 1.997
  radius: 0.058
- x: 4.478
  y: 2.971
  radius: 0.052
- x: 9.826
  y: 0.856
  radius: 0.086
- x: 13.527
  y: -0.725
  radius: 0.051
- x: 21.957
  y: 2.07
  radius: 0.062
- x: 13.634
  y: 0.545
  radius: 0.051
- x: 8.766
  y: 2.306
  radius: 0.053
- x: 2.01
  y: -2.832
  radius: 0.057
- x: 15.976
  y: -0.219
  radius: 0.051
- x: 13.82
  y: 3.949
  radius: 0.067
- x: 2.124
  y: -0.482
  radius: 0.065
- x: 2.007
  y: 3.286
  radius: 0.06
- x: 9.821
  y: 3.989
  radius: 0.063
- x: 21.962
  y: -0.32
  radius: 0.065
- x: 18.335
  y: -3.472
  radius: 0.053
- x: 8.737
  y: -0.037
  radius: 0.06
- x: 20.182
  y: -1.748
  radius: 0.052
- x: 6.977
  y: -2.688
  radius: 0.057
- x: 10.858
  y: -3.977
  radius: 0.07
- x: 5.101
  y: -0.67
  radius: 0.058
sensing_range: 10.0
time_limit: 106.0
seed: 3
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

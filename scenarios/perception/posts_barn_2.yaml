name: posts_barn_2
description: 209 seeded posts (seed 2) in a 20 m x 8 m field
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
- x: 7.232
  y: -1.612
  radius: 0.091
- x: 3.838
  y: 0.801
  radius: 0.086
- x: 5.758
  y: -3.559
  radius: 0.064
- x: 15.149
  y: 0.498
  radius: 0.058
- x: 10.653
  y: 1.354
  radius: 0.071
- x: 14.664
  y: 3.739
  radius: 0.084
- x: 9.832
  y: -2.502
  radius: 0.067
- x: 12.221
  y: 3.13
  radius: 0.089
- x: 8.363
  y: 3.394
  radius: 0.074
- x: 15.875
  y: -3.142
  radius: 0.055
- x: 6.038
  y: 3.076
  radius: 0.084
- x: 18.985
  y: 1.155
  radius: 0.07
- x: 12.332
  y: 0.748
  radius: 0.093
- x: 10.764
  y: 3.138
  radius: 0.081
- x: 18.587
  y: -0.016
  radius: 0.085
- x: 8.781
  y: 0.183
  radius: 0.061
- x: 4.014
  y: -3.691
  radius: 0.085
- x: 9.702
  y: 3.789
  radius: 0.08
- x: 17.318
  y: -0.742
  radius: 0.06
- x: 5.436
  y: -2.55
  radius: 0.08
- x: 3.988
  y: -0.395
  radius: 0.074
- x: 14.405
  y: 0.032
  radius: 0.097
- x: 17.008
  y: 0.596
  radius: 0.081
- x: 2.257
  y: -1.627
  radius: 0.05
- x: 18.549
  y: -3.117
  radius: 0.053
- x: 21.638
  y: -0.433
  radius: 0.066
- x: 2.98
  y: -0.883
  radius: 0.068
- x: 12.47
  y: -3.946
  radius: 0.057
- x: 6.198
  y: -0.476
  radius: 0.065
- x: 14.267
  y: -1.717
  radius: 0.095
- x: 21.237
  y: -3.525
  radius: 0.06
- x: 13.26
  y: 2.165
  radius: 0.053
- x: 20.067
  y: 2.936
  radius: 0.09
- x: 3.055
  y: 3.813
  radius: 0.081
- x: 3.722
  y: -1.961
  radius: 0.081
- x: 9.713
  y: -0.427
  radius: 0.09
- x: 12.974
  y: -1.686
  radius: 0.055
- x: 2.064
  y: 3.255
  radius: 0.084
- x: 6.1
  y: -1.937
  radius: 0.073
- x: 20.878
  y: -2.043
  radius: 0.082
- x: 9.202
  y: 1.579
  radius: 0.054
- x: 11.399
  y: 0.708
  radius: 0.081
- x: 15.856
  y: 3.131
  radius: 0.062
- x: 5.064
  y: -0.875
  radius: 0.078
- x: 21.211
  y: 1.684
  radius: 0.087
- x: 10.451
  y: -1.637
  radius: 0.083
- x: 16.738
  y: 3.057
  radius: 0.056
- x: 16.296
  y: -2.101
  radius: 0.054
- x: 16.904
  y: -3.662
  radius: 0.085
- x: 7.669
  y: -0.101
  radius: 0.095
- x: 17.98
  y: 0.919
  radius: 0.064
- x: 21.462
  y: -1.238
  radius: 0.084
- x: 21.78
  y: 3.708
  radius: 0.099
- x: 6.911
  y: 0.791
  radius: 0.072
- x: 6.628
  y: -3.477
  radius: 0.058
- x: 9.169
  y: -3.296
  radius: 0.058
- x: 2.893
  y: 0.983
  radius: 0.075
- x: 14.903
  y: -2.249
  radius: 0.097
- x: 5.63
  y: 1.905
  radius: 0.059
- x: 8.01
  y: -3.548
  radius: 0.088
- x: 18.749
  y: -1.209
  radius: 0.092
- x: 3.007
  y: 0.177
  radius: 0.063
- x: 10.597
  y: -0.452
  radius: 0.085
- x: 8.221
  y: 1.8
  radius: 0.055
- x: 11.251
  y: -2.106
  radius: 0.058
- x: 4.426
  y: 2.511
  radius: 0.084
- x: 13.054
  y: 1.059
  radius: 0.074
- x: 18.282
  y: 3.341
  radius: 0.091
- x: 8.862
  y: -1.057
  radius: 0.062
- x: 9.35
  y: 3.12
  radius: 0.066
- x: 3.838
  y: 1.839
  radius: 0.055
- x: 19.404
  y: -0.705
  radius: 0.089
- x: 4.59
  y: 0.867
  radius: 0.057
- x: 8.08
  y: -1.078
  radius: 0.081
- x: 4.602
  y: -2.521
  radius: 0.089
- x: 16.318
  y: -0.366
  radius: 0.064
- x: 19.494
  y: -2.385
  radius: 0.09
- x: 14.356
  y: 1.168
  radius: 0.084
- x: 7.11
  y: -2.689
  radius: 0.095
- x: 21.322
  y: 2.756
  radius: 0.076
- x: 14.582
  y: -3.911
  radius: 0.06
- x: 5.42
  y: 0.661
  radius: 0.06
- x: 12.931
  y: 3.598
  radius: 0.093
- x: 6.903
  y: 3.329
  radius: 0.07
- x: 21.941
  y: 0.505
  radius: 0.06
- x: 2.496
  y: -3.611
  radius: 0.083
- x: 20.479
  y: 1.184
  radius: 0.055
- x: 21.951
  y: -3.702
  radius: 0.071
- x: 16.151
  y: 1.853
  radius: 0.064
- x: 15.147
  y: 2.333
  radius: 0.052
- x: 12.381
  y: -0.233
  radius: 0.067
- x: 17.353
  y: -2.883
  radius: 0.097
- x: 12.833
  y: -3.234
  radius: 0.091
- x: 14.056
  y: -3.395
  radius: 0.058
- x: 13.462
  y: -0.558
  radius: 0.071
- x: 19.315
  y: -3.759
  radius: 0.073
- x: 17.987
  y: 2.495
  radius: 0.082
- x: 15.507
  y: -0.472
  radius: 0.057
- x: 17.03
  y: 1.705
  radius: 0.089
- x: 19.83
  y: -3.121
  radius: 0.079
- x: 20.676
  y: 3.454
  radius: 0.077
- x: 14.18
  y: 2.788
  radius: 0.07
- x: 13.878
  y: 3.839
  radius: 0.082
- x: 11.812
  y: 1.421
  radius: 0.077
- x: 8.369
  y: -2.473
  radius: 0.099
- x: 5.235
  y: 3.457
  radius: 0.092
- x: 16.084
  y: 3.887
  radius: 0.056
- x: 10.048
  y: 2.847
  radius: 0.054
- x: 21.682
  y: -2.318
  radius: 0.063
- x: 5.111
  y: -1.658
  radius: 0.057
- x: 14.731
  y: -0.913
  radius: 0.091
- x: 7.544
  y: 1.329
  radius: 0.081
- x: 21.93
  y: 1.942
  radius: 0.066
- x: 7.498
  y: 2.132
  radius: 0.068
- x: 18.448
  y: 1.809
  radius: 0.082
- x: 11.338
  y: -0.102
  radius: 0.071
- x: 20.536
  y: -0.561
  radius: 0.06
- x: 11.255
  y: 2.327
  radius: 0.065
- x: 12.445
  y: -1.088
  radius: 0.084
- x: 10.84
  y: 3.889
  radius: 0.056
- x: 2.043
  y: 2.043
  radius: 0.099
- x: 19.181
  y: 2.396
  radius: 0.061
- x: 2.967
  y: 3.054
  radius: 0.083
- x: 6.094
  y: 3.891
  radius: 0.065
- x: 19.651
  y: 0.074
  radius: 0.051
- x: 4.81
  y: -3.552
  radius: 0.069
- x: 16.59
  y: -1.24
  radius: 0.071
- x: 17.469
  y: 3.996
  radius: 0.051
- x: 20.502
  y: -3.845
  radius: 0.096
- x: 19.784
  y: -1.619
  radius: 0.079
- x: 17.533
  y: -1.503
  radius: 0.087
- x: 2.158
  y: -2.903
  radius: 0.069
- x: 11.351
  y: -3.09
  radius: 0.088
- x: 15.928
  y: -3.969
  radius: 0.056
- x: 21.01
  y: 0.549
  radius: 0.071
- x: 3.83
  y: 3.462
  radius: 0.063
- x: 9.368
  y: 0.809
  radius: 0.099
- x: 6.563
  y: -1.228
  radius: 0.072
- x: 18.242
  y: -3.804
  radius: 0.065
- x: 12.973
  y: 0.284
  radius: 0.084
- x: 6.254
  y: 1.3
  radius: 0.081
- x: 11.241
  y: -0.956
  radius: 0.054
- x: 2.966
  y: -2.225
  radius: 0.087
- x: 3.203
  y: -3.023
  radius: 0.069
- x: 4.656
  y: 0.032
  radius: 0.079
- x: 10.39
  y: -3.134
  radius: 0.086
- x: 3.105
  y: 1.952
  radius: 0.053
- x: 15.51
  y: 1.421
  radius: 0.078
- x: 9.113
  y: -2.138
  radius: 0.062
- x: 11.821
  y: 3.82
  radius: 0.08
- x: 12.375
  y: -2.488
  radius: 0.073
- x: 15.949
  y: 0.418
  radius: 0.064
- x: 18.5
  y: -2.164
  radius: 0.066
- x: 15.684
  y: -1.261
  radius: 0.051
- x: 19.821
  y: 1.98
  radius: 0.088
- x: 8.741
  y: 2.496
  radius: 0.096
- x: 6.181
  y: 0.444
  radius: 0.066
- x: 17.783
  y: -0.13
  radius: 0.087
- x: 11.575
  y: -3.994
  radius: 0.065
- x: 14.773
  y: -3.052
  radius: 0.056
- x: 19.41
  y: 3.65
  radius: 0.069
- x: 10.146
  y: 0.798
  radius: 0.052
- x: 13.896
  y: -2.428
  radius: 0.09
- x: 4.191
  y: -1.351
  radius: 0.054
- x: 2.046
  y: 0.434
  radius: 0.075
- x: 9.861
  y: 2.065
  radius: 0.092
- x: 12.021
  y: 2.347
  radius: 0.074
- x: 2.205
  y: -0.34
  radius: 0.099
- x: 6.979
  y: -0.541
  radius: 0.097
- x: 6.769
  y: 1.885
  radius: 0.075
- x: 20.605
  y: 2.39
  radius: 0.076
- x: 9.945
  y: -3.989
  radius: 0.08
- x: 3.222
  y: -3.964
  radius: 0.087
- x: 8.848
  y: -3.937
  radius: 0.051
- x: 20.639
  y: -2.888
  radius: 0.069
- x: 4.643
  y: 1.725
  radius: 0.055
- x: 13.411
  y: -3.955
  radius: 0.094
- x: 7.594
  y: 3.819
  radius: 0.058
- x: 19.789
  y: 0.885
  radius: 0.069
- x: 9.678
  y: -1.359
  radius: 0.078
- x: 8.899
  y: 3.915
  radius: 0.055
- x: 2.087
  y: 1.242
  radius: 0.093
- x: 10.813
  y: -3.872
  radius: 0.088
- x: 7.671
  y: 2.927
  radius: 0.065
- x: 8.275
  y: 1.008
  radius: 0.092
- x: 14.169
  y: 1.935
  radius: 0.097
- x: 12.627
  y: 1.788
  radius: 0.067
- x: 5.245
  y: 2.662
  radius: 0.075
- x: 16.351
  y: 1.096
  radius: 0.088
- x: 16.592
  y: -2.779
  radius: 0.065
- x: 13.762
  y: 0.482
  radius: 0.074
- x: 6.326
  y: -2.755
  radius: 0.06
- x: 4.435
  y: 3.853
  radius: 0.055
- x: 7.307
  y: -3.934
  radius: 0.096
- x: 11.948
  y: -1.842
  radius: 0.054
- x: 5.795
  y: -1.2
  radius: 0.085
- x: 6.692
  y: 2.625
  radius: 0.054
- x: 13.369
  y: 2.912
  radius: 0.086
- x: 17.453
  y: 3.172
  radius: 0.067
- x: 15.116
  y: 3.124
  radius: 0.071
- x: 17.009
  y: -2.107
  radius: 0.051
- x: 3.557
  y: 2.58
  radius: 0.058
- x: 20.548
  y: -1.357
  radius: 0.07
- x: 5.529
  y: -0.074
  radius: 0.069
- x: 13.593
  y: -1.301
  radius: 0.062
- x: 15.651
  y: -2.447
  radius: 0.066
- x: 17.148
  y: 2.454
  radius: 0.066
- x: 20.116
  y: 3.977
  radius: 0.052
- x: 13.142
  y: -2.459
  radius: 0.052
sensing_range: 10.0
time_limit: 106.0
seed: 2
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

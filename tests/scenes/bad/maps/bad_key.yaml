image: corrupt.pgm
origin: [0.0, 0.0, 0.0]
resolutoin: 0.05

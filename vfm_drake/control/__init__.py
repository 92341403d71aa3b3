"""The controller side: Algorithm 1's supervisor, the position law of eq. 14 and the
steering frame, wired by ``make_controller`` against either station's ports."""

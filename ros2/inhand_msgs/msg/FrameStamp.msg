# /inhand/frame, one per depth frame: the loop cycle the frame belongs to and its exact
# timestamp (the image's header stamp is the same instant rounded to the nanosecond).
uint64 step
# Session clock, seconds.
float64 timestamp

# The registration (ICP) behind a grasp estimate.
# Whether it converged and was trusted.
bool converged
# Its status in words.
string status
uint64 iterations
# Fraction of the view's points that found a correspondence.
float64 inlier_ratio
# Point-to-plane RMSE of the inliers, metres.
float64 rmse

"""Visual outputs of an episode: the overlay video (paper Fig. 2 style) and the speed profile plot."""

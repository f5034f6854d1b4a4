"""Map matching of GPS traces to the road network: HMM (Newson & Krumm 2009) with Viterbi decoding,
batch and online (fixed lag)."""

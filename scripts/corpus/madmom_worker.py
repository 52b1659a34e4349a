"""madmom's estimates for a list of audio files; run by evaluate.py with the scratch venv's
python (scripts/corpus/setup_madmom.sh), never imported by the project's own python.

    .venv-madmom/bin/python scripts/corpus/madmom_worker.py < jobs.json
    jobs.json: [[audio.wav, out.json], ...]; each out.json gets
    {beats_offline, beats_online, onsets, downbeats, key, seconds: {...}}

Everything uses madmom's bundled models with the settings of its own programs:
  beats_offline  RNNBeatProcessor + DBNBeatTrackingProcessor(fps=100)        (DBNBeatTracker single)
  beats_online   RNNBeatProcessor(online=True) + DBNBeatTrackingProcessor(fps=100, online=True):
                 the causal LSTM models and the forward algorithm, a beat reported in the
                 frame it is decided (DBNBeatTracker online)
  onsets         CNNOnsetProcessor + OnsetPeakPickingProcessor(threshold=0.54, smooth=0.05,
                 pre_max=post_max=0.01)                                    (CNNOnsetDetector)
  downbeats      RNNDownBeatProcessor + DBNDownBeatTrackingProcessor(beats_per_bar=[3, 4], fps=100)
                 (DBNDownBeatTracker's defaults: no 2-beat bars)
  key            CNNKeyRecognitionProcessor + key_prediction_to_label      (KeyRecognition)
"""
import json
import os
import sys
import time


def main():
    from madmom.features.beats import DBNBeatTrackingProcessor, RNNBeatProcessor
    from madmom.features.downbeats import DBNDownBeatTrackingProcessor, RNNDownBeatProcessor
    from madmom.features.key import CNNKeyRecognitionProcessor, key_prediction_to_label
    from madmom.features.onsets import CNNOnsetProcessor, OnsetPeakPickingProcessor

    beat_rnn, beat_dbn = RNNBeatProcessor(), DBNBeatTrackingProcessor(fps=100)
    online_rnn = RNNBeatProcessor(online=True)
    onset_cnn = CNNOnsetProcessor()
    onset_pp = OnsetPeakPickingProcessor(fps=100, threshold=0.54, smooth=0.05, pre_max=0.01, post_max=0.01)
    down_rnn, down_dbn = RNNDownBeatProcessor(), DBNDownBeatTrackingProcessor(beats_per_bar=[3, 4], fps=100)
    key_cnn = CNNKeyRecognitionProcessor()
    for wav, out in json.load(sys.stdin):
        if os.path.exists(out):
            continue
        res, secs = {}, {}
        t = time.perf_counter()
        res["beats_offline"] = beat_dbn(beat_rnn(wav)).tolist()
        secs["beats_offline"] = time.perf_counter() - t
        t = time.perf_counter()
        online_dbn = DBNBeatTrackingProcessor(fps=100, online=True)  # fresh state per file
        res["beats_online"] = online_dbn(online_rnn(wav)).tolist()
        secs["beats_online"] = time.perf_counter() - t
        t = time.perf_counter()
        res["onsets"] = onset_pp(onset_cnn(wav)).tolist()
        secs["onsets"] = time.perf_counter() - t
        t = time.perf_counter()
        d = down_dbn(down_rnn(wav))
        res["downbeats"] = [float(x[0]) for x in d if int(x[1]) == 1]
        secs["downbeats"] = time.perf_counter() - t
        t = time.perf_counter()
        res["key"] = key_prediction_to_label(key_cnn(wav))
        secs["key"] = time.perf_counter() - t
        res["seconds"] = secs
        tmp = out + ".tmp"
        with open(tmp, "w") as f:
            json.dump(res, f)
        os.replace(tmp, out)
        print(f"madmom {os.path.basename(wav)}: {sum(secs.values()):.1f} s", file=sys.stderr, flush=True)


if __name__ == "__main__":
    main()

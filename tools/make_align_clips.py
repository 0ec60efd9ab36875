#!/usr/bin/env python3
"""Speech with known phone boundaries from speakers that are not ours, for measuring the aligner.

Each sentence of tools/harvard.txt (Harvard lists 1-2, numbered 1-20) and
tools/harvard-list3.txt (list 3, numbered 21-30) is spoken by
  slt     Festival with the HTS voice cmu_us_slt_arctic_hts (a woman; Debian festvox-us-slt-hts)
  ked     Festival with the ked diphone voice (a man; Debian festvox-kdlpc16k)
  kal     Festival with the kal diphone voice (the speaker of our own default voice: a sanity
          check, not a foreign speaker)
  espeak  espeak-ng (en-us, formant synthesis), phoneme boundaries from its phoneme events
and written as OUT/VOICE/NN.wav with OUT/VOICE/NN.json beside it:
  {"voice", "text", "sample_rate", "phones": [[name, start_s, end_s], ...],
   "words": [[word, start_s, end_s], ...]}
Phone names are mapped to ARPAbet (our phone set, `pau` for silence); the original symbol is
kept in "source_phones". Festival reports each utterance's segment ends and word starts/ends
itself (the Segment and Word relations); espeak-ng reports the sample at which each phoneme
starts (espeakEVENT_PHONEME, through libespeak-ng with ctypes).

Needs Debian festival, festvox-us-slt-hts, festvox-kdlpc16k, festvox-kallpc16k, espeak-ng.

    python3 tools/make_align_clips.py OUT [--voices slt,ked,kal,espeak] [--sentences 1-30]
    python3 tools/make_align_clips.py --test-clips tests/data/align

--test-clips makes the few short clips the tests use, from sentences of Harvard list 2 (which
the aligner was not tuned on), each in another format: slt as FLAC at its own 32 kHz, ked as
a 16 kHz WAV and an MP3 (ffmpeg, libmp3lame), espeak-ng as 22.05 kHz stereo Ogg Vorbis (sox);
and the two sentences of the lip-sync pixel test (tests/lipsync_pixels.rs) spoken by each of
the three, as FLAC at the voice's own rate.
"""

import argparse
import ctypes
import json
import os
import re
import subprocess
import tempfile
import wave

HERE = os.path.dirname(os.path.abspath(__file__))

FESTIVAL_VOICES = {
    "slt": "voice_cmu_us_slt_arctic_hts",
    "ked": "voice_ked_diphone",
    "kal": "voice_kal_diphone",
}

# Festival's US "radio" phone set to ARPAbet.
FESTIVAL_MAP = {
    "ax": "ah", "axr": "er", "ix": "ih", "dx": "t", "el": "l", "em": "m", "en": "n",
    "nx": "n", "hv": "hh", "h#": "pau", "#": "pau", "sil": "pau",
}

# espeak-ng's English phoneme mnemonics to ARPAbet (the nearest single phone).
ESPEAK_MAP = {
    "@": "ah", "@2": "ah", "@5": "ah", "@L": "l", "3": "er", "3:": "er", "a": "ae", "a#": "ah",
    "A:": "aa", "A@": "aa", "A": "aa", "aa": "ae", "aI": "ay", "aI@": "ay", "aU": "aw",
    "e": "eh", "e@": "eh", "eI": "ey", "E": "eh", "i": "iy", "i:": "iy", "i@": "iy", "i@3": "iy",
    "I": "ih", "I#": "ih", "I2": "ih", "o@": "ao", "O": "ao", "O:": "ao", "O@": "ao",
    "O2": "aa", "0": "aa", "OI": "oy", "oU": "ow", "oU#": "ow", "u:": "uw", "U": "uh",
    "U@": "uh", "V": "ah", "p": "p", "b": "b", "t": "t", "d": "d", "k": "k", "g": "g",
    "f": "f", "v": "v", "T": "th", "D": "dh", "s": "s", "z": "z", "S": "sh", "Z": "zh",
    "h": "hh", "tS": "ch", "dZ": "jh", "m": "m", "n": "n", "N": "ng", "l": "l", "r": "r",
    "r-": "r", "w": "w", "j": "y", "t#": "t", "n-": "n", "l/": "l", "_": "pau", "_:": "pau",
    "_!": "pau", "_|": "pau", "aI3": "ay", "aU@": "aw",
}

# espeak-ng symbols that modify the phoneme before them (palatalisation): merged into it.
ESPEAK_MODIFIERS = {";"}


def read_sentences(spec):
    """Sentences by number: 1-20 are tools/harvard.txt (lists 1-2), 21-30 list 3."""
    lines = [
        l.strip()
        for name in ("harvard.txt", "harvard-list3.txt")
        for l in open(os.path.join(HERE, name), encoding="utf-8")
        if l.strip() and not l.startswith("#")
    ]
    lo, hi = (int(x) for x in spec.split("-"))
    return list(enumerate(lines, start=1))[lo - 1 : hi]


def scheme_string(s):
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def festival_voice(voice, sentences, out):
    """One Festival run speaks every sentence and saves its segments and words."""
    script = [f"({FESTIVAL_VOICES[voice]})"]
    for n, text in sentences:
        base = os.path.join(out, f"{n:02d}")
        script.append(
            f"(set! utt (SynthText {scheme_string(text)}))"
            f"(utt.save.wave utt {scheme_string(base + '.wav')} 'riff)"
            f"(set! fd (fopen {scheme_string(base + '.fest')} \"w\"))"
            "(mapcar (lambda (s) (format fd \"S %s %f\\n\" (item.name s) (item.feat s \"end\")))"
            " (utt.relation.items utt 'Segment))"
            "(mapcar (lambda (w) (format fd \"W %s %f %f\\n\" (item.name w)"
            " (item.feat w \"word_start\") (item.feat w \"word_end\")))"
            " (utt.relation.items utt 'Word))"
            "(fclose fd)"
        )
    with tempfile.NamedTemporaryFile("w", suffix=".scm", delete=False) as f:
        f.write("\n".join(script) + "\n")
        path = f.name
    try:
        subprocess.run(["festival", "-b", path], check=True)
    finally:
        os.unlink(path)
    for n, text in sentences:
        base = os.path.join(out, f"{n:02d}")
        phones, words, source = [], [], []
        t = 0.0
        for line in open(base + ".fest", encoding="utf-8"):
            kind, *rest = line.split()
            if kind == "S":
                name, end = rest[0], float(rest[1])
                source.append(name)
                phones.append([FESTIVAL_MAP.get(name, name), round(t, 6), round(end, 6)])
                t = end
            elif kind == "W":
                words.append([rest[0], float(rest[1]), float(rest[2])])
        os.unlink(base + ".fest")
        write_reference(base, voice, text, phones, words, source)


class EspeakEvent(ctypes.Structure):
    _fields_ = [
        ("type", ctypes.c_int), ("unique_identifier", ctypes.c_uint),
        ("text_position", ctypes.c_int), ("length", ctypes.c_int),
        ("audio_position", ctypes.c_int), ("sample", ctypes.c_int),
        ("user_data", ctypes.c_void_p), ("id", ctypes.c_char * 8),
    ]


def espeak_voice(sentences, out):
    lib = ctypes.CDLL("libespeak-ng.so.1")
    callback_type = ctypes.CFUNCTYPE(
        ctypes.c_int, ctypes.POINTER(ctypes.c_short), ctypes.c_int, ctypes.POINTER(EspeakEvent)
    )
    # Synchronous output, phoneme events on.
    rate = lib.espeak_Initialize(2, 0, None, 1)
    lib.espeak_SetVoiceByName(b"en-us")
    state = {"samples": [], "events": []}

    def callback(wav, n, events):
        if wav and n > 0:
            state["samples"].extend(wav[i] for i in range(n))
        i = 0
        while events[i].type != 0:
            e = events[i]
            if e.type == 7:  # espeakEVENT_PHONEME
                state["events"].append((e.sample, e.id.decode("latin-1")))
            elif e.type == 1:  # espeakEVENT_WORD
                state["events"].append((e.sample, ("WORD", e.text_position, e.length)))
            i += 1
        return 0

    keep = callback_type(callback)
    lib.espeak_SetSynthCallback(keep)
    for n, text in sentences:
        state["samples"], state["events"] = [], []
        data = text.encode("utf-8")
        lib.espeak_Synth(ctypes.c_char_p(data), len(data) + 1, 0, 1, 0, 1, None, None)
        lib.espeak_Synchronize()
        base = os.path.join(out, f"{n:02d}")
        with wave.open(base + ".wav", "wb") as w:
            w.setnchannels(1)
            w.setsampwidth(2)
            w.setframerate(rate)
            w.writeframes(b"".join(int(s).to_bytes(2, "little", signed=True) for s in state["samples"]))
        total = len(state["samples"]) / rate
        marks = [(s / rate, p) for s, p in state["events"] if not isinstance(p, tuple)]
        phones, source = [], []
        if marks and marks[0][0] > 0:
            phones.append(["pau", 0.0, round(marks[0][0], 6)])
            source.append("_")
        for k, (t, p) in enumerate(marks):
            end = marks[k + 1][0] if k + 1 < len(marks) else total
            if end <= t:
                continue
            if p in ESPEAK_MODIFIERS and phones:
                phones[-1][2] = round(end, 6)
                continue
            source.append(p)
            phones.append([ESPEAK_MAP.get(p, p), round(t, 6), round(end, 6)])
        words = espeak_words(text, state["events"], rate, phones)
        write_reference(base, "espeak", text, merge_pauses(phones), words, source)


def espeak_words(text, events, rate, phones):
    """Word spans: from the first phoneme after a word event to the start of the next word (or
    the pause that follows)."""
    starts = []
    for k, (s, p) in enumerate(events):
        if isinstance(p, tuple):
            _, pos, length = p
            word = text[pos - 1 : pos - 1 + length]
            nxt = next((s2 for s2, p2 in events[k + 1 :] if not isinstance(p2, tuple)), s)
            starts.append([re.sub(r"[^\w']", "", word), nxt / rate])
    words = []
    for k, (w, t) in enumerate(starts):
        end = starts[k + 1][1] if k + 1 < len(starts) else None
        if end is None:
            speech = [p for p in phones if p[0] != "pau" and p[1] >= t - 1e-9]
            end = speech[-1][2] if speech else t
        else:
            # Up to the last phone that ends by the next word's start, not into a pause.
            inside = [p for p in phones if p[1] >= t - 1e-9 and p[2] <= end + 1e-9 and p[0] != "pau"]
            end = inside[-1][2] if inside else end
        words.append([w, round(t, 6), round(end, 6)])
    return words


def merge_pauses(phones):
    out = []
    for p in phones:
        if out and p[0] == "pau" and out[-1][0] == "pau":
            out[-1][2] = p[2]
        else:
            out.append(list(p))
    return out


def write_reference(base, voice, text, phones, words, source):
    with wave.open(base + ".wav", "rb") as w:
        rate = w.getframerate()
    ref = {
        "voice": voice,
        "text": text,
        "sample_rate": rate,
        "phones": phones,
        "words": words,
        "source_phones": source,
    }
    with open(base + ".json", "w", encoding="utf-8") as f:
        json.dump(ref, f)
        f.write("\n")


# The two sentences of tests/lipsync_pixels.rs, full of bilabials and open vowels: sentence 0.
LIPSYNC_TEXT = (
    "Papa bought a map of the moon, and mama made more jam. "
    "My mom and dad walked down to the park by the pond."
)

# (voice, sentence, output name, conversion)
TEST_CLIPS = [
    ("slt", 12, "slt-12.flac", ["sox", "{wav}", "{out}"]),
    ("ked", 14, "ked-14.wav", ["sox", "{wav}", "-b", "16", "{out}"]),
    ("ked", 14, "ked-14.mp3", ["ffmpeg", "-loglevel", "error", "-y", "-i", "{wav}", "-codec:a", "libmp3lame", "-b:a", "64k", "{out}"]),
    ("espeak", 16, "espeak-16.ogg", ["sox", "{wav}", "-c", "2", "{out}"]),
    ("slt", 0, "slt-lipsync.flac", ["sox", "{wav}", "{out}"]),
    ("ked", 0, "ked-lipsync.flac", ["sox", "{wav}", "{out}"]),
    ("espeak", 0, "espeak-lipsync.flac", ["sox", "{wav}", "{out}"]),
]


def test_clips(out):
    os.makedirs(out, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for voice, n, name, convert in TEST_CLIPS:
            made = os.path.join(tmp, voice)
            if not os.path.exists(os.path.join(made, f"{n:02d}.json")):
                os.makedirs(made, exist_ok=True)
                sentences = [(0, LIPSYNC_TEXT)] if n == 0 else read_sentences(f"{n}-{n}")
                if voice == "espeak":
                    espeak_voice(sentences, made)
                else:
                    festival_voice(voice, sentences, made)
            wav = os.path.join(made, f"{n:02d}.wav")
            target = os.path.join(out, name)
            subprocess.run([a.format(wav=wav, out=target) for a in convert], check=True)
            ref = json.load(open(os.path.join(made, f"{n:02d}.json"), encoding="utf-8"))
            with open(os.path.splitext(target)[0] + ".json", "w", encoding="utf-8") as f:
                json.dump(ref, f, indent=1)
                f.write("\n")
            print(f"{target}: {ref['text']}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out", nargs="?")
    ap.add_argument("--voices", default="slt,ked,kal,espeak")
    ap.add_argument("--sentences", default="1-30", help="a range of sentence numbers (1-30)")
    ap.add_argument("--test-clips", metavar="DIR", help="make the tests' clips in DIR")
    args = ap.parse_args()
    if args.test_clips:
        test_clips(args.test_clips)
        return
    if not args.out:
        ap.error("give OUT (or --test-clips DIR)")
    sentences = read_sentences(args.sentences)
    for voice in args.voices.split(","):
        out = os.path.join(args.out, voice)
        os.makedirs(out, exist_ok=True)
        if voice == "espeak":
            espeak_voice(sentences, out)
        else:
            festival_voice(voice, sentences, out)
        print(f"{voice}: {len(sentences)} sentences in {out}")


if __name__ == "__main__":
    main()

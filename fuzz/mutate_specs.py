#!/usr/bin/env python3
"""Mutated-spec pass over the hb binary (docs/reliability.md, "Panics counted").

    python3 fuzz/mutate_specs.py target/debug/hb RUNS SEED REPORT

Each run takes one of examples/*.toml, applies 1 to 3 random edits (a number replaced by an
extreme value, a line deleted or repeated, a stray character) and runs one command on it with
a 20 s watchdog. The report counts exit codes, panics (a `panicked` message or exit 101),
runs over 20 s, and exit-2 messages without a `file:line:col`, each finding with its spec."""
import collections, glob, os, random, re, subprocess, sys, tempfile, time
HB = os.path.abspath(sys.argv[1]); N = int(sys.argv[2]); SEED = int(sys.argv[3]); OUT = sys.argv[4]
random.seed(SEED)
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WORK = tempfile.mkdtemp(prefix='hb-mutate-')
examples = sorted(glob.glob(os.path.join(ROOT, 'examples', '*.toml')))
texts = {p: open(p).read() for p in examples}
VALUES = ['0', '-1', '1e300', '-1e300', '1e-300', '1e308', '5e-324', 'nan', 'inf', '-inf',
          '1e15', '9007199254740993', '"x"', '[]', '[1, 2]', '{}', '1e14', '0.5', '100000',
          '-0.0', 'true', '2.5e9', '7']
NUM = re.compile(r'(?<![\w.])-?\d+(\.\d+)?([eE][-+]?\d+)?(?![\w.])')
def mutate(text):
    lines = text.split('\n')
    for _ in range(random.randint(1, 3)):
        r = random.random()
        nums = [m for m in NUM.finditer(text)]
        if r < 0.6 and nums:
            m = random.choice(nums)
            text = text[:m.start()] + random.choice(VALUES) + text[m.end():]
        elif r < 0.75:
            lines = text.split('\n'); i = random.randrange(len(lines)); del lines[i]; text = '\n'.join(lines)
        elif r < 0.9:
            lines = text.split('\n'); i = random.randrange(len(lines)); lines.insert(i, lines[random.randrange(len(lines))]); text = '\n'.join(lines)
        else:
            i = random.randrange(max(1, len(text))); text = text[:i] + random.choice(['=', '[', ']', '"', ',', '\x00', '\xff', '{']) + text[i:]
    return text
COMMANDS = [['solve'], ['solve', '--json'], ['continue', '--out', '{d}/o.csv'], ['sweep'],
            ['target'], ['simulate'], ['validate'], ['solve', '--harmonics', '3']]
stats = collections.Counter(); findings = []
t0 = time.time()
for n in range(N):
    src = random.choice(examples)
    text = mutate(texts[src])
    d = os.path.join(WORK, str(n % 50)); os.makedirs(d, exist_ok=True)
    spec = f'{d}/spec.toml'
    with open(spec, 'w', encoding='utf-8', errors='surrogateescape') as f: f.write(text)
    c = random.choice(COMMANDS)
    cmd = [HB, c[0], spec] + [a.format(d=d) for a in c[1:]]
    try:
        p = subprocess.run(cmd, capture_output=True, timeout=20, cwd=os.path.join(ROOT, 'examples'))
        code = p.returncode; err = p.stderr.decode('utf-8', 'replace')
    except subprocess.TimeoutExpired:
        stats['timeout'] += 1; findings.append(('timeout', ' '.join(cmd[1:2]), src, text)); continue
    stats[f'exit {code}'] += 1
    if 'panicked' in err or code == 101 or code < 0 and code != -9:
        stats['panic'] += 1; findings.append(('panic', ' '.join(cmd[1:]), src, text, err[-500:]))
    elif code == 2 and not re.search(r'spec\.toml:\d+:\d+', err) and '--' not in err.split('\n')[0]:
        stats['exit 2 without position'] += 1; findings.append(('noposition', c[0], src, err[:300]))
    elif code not in (0, 1, 2):
        stats[f'odd {code}'] += 1; findings.append(('odd', code, src, err[:300]))
el = time.time() - t0
with open(OUT, 'w') as f:
    f.write(f'{N} runs in {el:.0f} s, seed {SEED}\n{dict(stats)}\n')
    for x in findings: f.write(repr(x) + '\n')
print(open(OUT).read()[:3000])

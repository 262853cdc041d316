"""The report's stylesheet, inlined so ``report.html`` is one self-contained file."""

CSS = """
:root { --fg: #1f2328; --muted: #59636e; --line: #d1d9e0; --bg-alt: #f6f8fa; }
body { font: 15px/1.55 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif;
       color: var(--fg); max-width: 980px; margin: 2rem auto; padding: 0 1.25rem; }
h1, h2, h3, h4 { line-height: 1.25; margin: 1.6em 0 0.5em; }
h1 { font-size: 1.9rem; border-bottom: 1px solid var(--line); padding-bottom: 0.3em; }
h2 { font-size: 1.4rem; border-bottom: 1px solid var(--line); padding-bottom: 0.2em; }
code { font: 0.88em ui-monospace, SFMono-Regular, Menlo, Consolas, monospace;
       background: var(--bg-alt); padding: 0.1em 0.3em; border-radius: 4px; }
table { border-collapse: collapse; margin: 1rem 0; font-size: 0.93rem; }
caption { caption-side: bottom; color: var(--muted); font-size: 0.88rem; padding-top: 0.4em;
          text-align: left; }
th, td { border: 1px solid var(--line); padding: 0.35em 0.7em; text-align: left; }
th { background: var(--bg-alt); font-weight: 600; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
tbody tr:nth-child(even) { background: #fbfcfd; }
figure { margin: 1.2rem 0; }
figure img { max-width: 100%; height: auto; border: 1px solid var(--line); }
figcaption { color: var(--muted); font-size: 0.9rem; margin-top: 0.4em; }
.status { display: inline-block; padding: 0.05em 0.6em; border-radius: 999px;
          font-size: 0.82em; font-weight: 600; letter-spacing: 0.02em; border: 1px solid; }
.status-ok { color: #1a7f37; background: #dafbe1; border-color: #4ac26b; }
.status-partial { color: #7d4e00; background: #fff8c5; border-color: #d4a72c; }
.status-failed { color: #cf222e; background: #ffebe9; border-color: #ff8182; }
.status-not-reproduced { color: #8250df; background: #fbefff; border-color: #c297ff; }
.status-invalid { color: #9a6700; background: #fff1e5; border-color: #e16f24; }
.status-skipped { color: var(--muted); background: var(--bg-alt); border-color: var(--line); }
""".strip()

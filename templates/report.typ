// spancheck assessment report (Typst). Reads report-data.json written next to this file by
// `spancheck assess --format pdf`; every string comes from the data file and is inserted as
// text, never evaluated as markup. Compile: typst compile --root <dir> report.typ report.pdf
#let d = json("report-data.json")
#let pass-col = rgb("#1b7a3a")
#let fail-col = rgb("#b3261e")
#let muted = rgb("#5f6368")
#let verdict-col(v) = if v == "PASS" or v == "pass" { pass-col } else if v == "FAIL" or v == "fail" { fail-col } else { muted }

#set document(title: d.title, author: "spancheck")
#set page(
  paper: "a4",
  margin: (x: 1.8cm, top: 2cm, bottom: 2cm),
  header: context {
    if counter(page).get().first() > 1 [
      #set text(8pt, fill: muted)
      #d.title #h(1fr) #d.date
    ]
  },
  footer: context [
    #set text(8pt, fill: muted)
    spancheck #h(1fr) page #counter(page).display() of #counter(page).final().first()
  ],
)
#set text(font: "Libertinus Serif", size: 10pt, lang: "en")
#set par(justify: false)
#show heading.where(level: 1): set text(15pt)
#show heading.where(level: 2): it => { v(0.6em); text(12pt, weight: "bold", it.body); v(0.2em) }
#set table(stroke: (x, y) => (bottom: 0.4pt + rgb("#c0c4c9")), inset: (x: 4pt, y: 3pt))
#show table: set text(8.5pt)
// A row never splits across pages (the header row repeats on the next page instead).
#set table.cell(breakable: false)

#let kv(rows) = table(
  columns: (40%, 60%),
  stroke: (x, y) => (bottom: 0.4pt + rgb("#c0c4c9")),
  ..rows.map(r => (text(fill: muted, r.at(0)), r.at(1))).flatten()
)
#let items(rows) = kv(rows.map(i => (i.label, i.value)))

#let verdict-table(rows, last) = table(
  columns: (auto, 1fr, auto, auto, auto, auto, 1fr),
  align: (left, left, right, right, right, left, left),
  table.header([*Rule*], [*Document, clause*], [*Value*], [*Limit*], [*Util.*], [*Status*], strong[#last]),
  ..rows.map(v => (
    v.rule_id,
    [#v.clause \ #text(fill: muted, v.quantity)],
    v.value, v.limit, v.utilisation,
    text(fill: verdict-col(v.status), weight: "bold", v.status),
    v.note,
  )).flatten()
)

= #d.title
#text(fill: muted)[spancheck assessment report · #d.date]
#if d.description != none [ \ #d.description ]

== Summary
#text(fill: pass-col, weight: "bold")[#d.bridges_passed pass] · #text(fill: fail-col, weight: "bold")[#d.bridges_failed fail] at their proposed speed. Bridges are listed worst first.

#table(
  columns: (auto, 1fr, auto, auto, auto, auto, auto, auto),
  align: (left, left, right, right, right, right, left, left),
  table.header([*Bridge*], [*Name*], [*Span (m)*], [*f1 (Hz)*], [*Proposed (km/h)*], [*Permissible (km/h)*], [*Governing rule*], [*Verdict*]),
  ..d.summary.map(r => (
    r.id, r.name, r.span_m, r.f1_hz, r.proposed_kmh, r.permissible_kmh, r.governing_rule,
    text(fill: verdict-col(r.verdict), weight: "bold", r.verdict),
  )).flatten()
)
#if d.invalid_bridges.len() > 0 [
  == Bridges not assessed (invalid entries)
  #for e in d.invalid_bridges [ - #raw(e) ]
]

== Sweep settings
#kv(d.settings)

#for b in d.bridges [
  #pagebreak()
  #let name = b.identification.find(i => i.label == "Name")
  = #b.id #if name != none [ — #name.value ]
  #block(
    stroke: 1.5pt + verdict-col(b.verdict), radius: 4pt, inset: 8pt, width: 100%,
    [#text(14pt, weight: "bold", fill: verdict-col(b.verdict), b.verdict) \ #b.headline],
  )
  #grid(
    columns: (1fr, 1fr), gutter: 12pt,
    [
      == Identification
      #items(b.identification)
      == Natural frequencies
      #items(b.frequencies)
    ],
    [
      == Inputs
      #items(b.inputs)
    ],
  )
  == Resonance speeds
  #grid(
    columns: (1fr, 1.4fr), gutter: 12pt,
    table(
      columns: 4, align: right,
      table.header([*n*], [*v (m/s)*], [*v (km/h)*], [*S1*]),
      ..b.predicted.map(r => (r.n, r.speed_m_per_s, r.speed_kmh, r.s1)).flatten()
    ),
    table(
      columns: 6, align: (left, right, right, right, right, right),
      table.header([*Track*], [*n*], [*v (m/s)*], [*v (km/h)*], [*S1*], [*d (mm)*]),
      ..b.observed.map(r => (r.track, r.n, r.speed_m_per_s, r.speed_kmh, r.s1, r.displacement_mm)).flatten()
    ),
  )
  #text(8pt, fill: muted)[Left: predicted v = f1·Lc/n in the swept range. Right: observed peaks of the maximum midspan displacement versus speed.]
  #if b.problems.len() > 0 [
    == Runs that did not complete normally
    #items(b.problems)
  ]
  == Verdicts at the proposed speed
  #verdict-table(b.at_proposed, "Note")
  == Worst case of each rule over the swept range
  #verdict-table(b.worst, "Where")
  #if b.not_applicable.len() > 0 [
    == Rules not applicable to this bridge
    #text(fill: muted)[Not applicable at any swept speed, so not in the tables above:]
    #items(b.not_applicable)
  ]
  == Figures
  #for f in b.figures [
    #figure(image(f.file, width: 100%), caption: f.caption)
  ]
]

#pagebreak()
== Sign-off
#table(
  columns: (auto, 1fr, auto, 1fr),
  inset: (x: 4pt, y: 9pt),
  table.header([*Role*], [*Name*], [*Date*], [*Signature*]),
  ..d.signoff.map(s => (s.role, s.name, s.date, [])).flatten()
)

== Reproducibility manifest
#kv(d.manifest.map(r => (r.at(0), text(font: "DejaVu Sans Mono", size: 7.5pt, r.at(1)))))
#table(
  columns: (auto, 1fr),
  table.header([*Input file*], [*SHA-256*]),
  ..d.inputs.map(r => (text(font: "DejaVu Sans Mono", size: 7.5pt, r.at(0)), text(font: "DejaVu Sans Mono", size: 7.5pt, r.at(1)))).flatten()
)
#text(fill: muted)[Re-check with `spancheck verify results.json`: it re-hashes these files and re-runs a sample of the runs.]

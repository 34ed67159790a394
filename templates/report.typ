// spancheck assessment report (Typst). Reads report-data.json written next to this file by
// `spancheck assess --format pdf`; every string comes from the data file and is inserted as
// text, never evaluated as markup. Compile: typst compile --root <dir> report.typ report.pdf
// The PDF of one bridge: typst compile --root <dir> --input bridge=<id> report.typ <id>.pdf
#let d = json("report-data.json")
#let only = sys.inputs.at("bridge", default: none)
#let pass-col = rgb("#1b7a3a")
#let fail-col = rgb("#b3261e")
#let muted = rgb("#5f6368")
#let line-col = rgb("#c0c4c9")
#let oos-col = rgb("#9a6700")
#let verdict-col(v) = if v == "PASS" or v == "pass" { pass-col } else if v == "FAIL" or v == "fail" { fail-col } else if v == "OUT OF SCOPE" or v == "out of scope" { oos-col } else { muted }
#let field(label) = d.cover.fields.find(i => i.label == label).value
#let docref = {
  let parts = ()
  if field("Document number") != "" { parts.push(field("Document number")) }
  if field("Revision") != "" { parts.push("rev. " + field("Revision")) }
  if field("Status") != "" { parts.push(field("Status")) }
  parts.join(" · ", default: "")
}

#set document(title: d.cover.title, author: "spancheck")
#set page(
  paper: "a4",
  margin: (x: 1.8cm, top: 2cm, bottom: 2cm),
  header: context {
    if counter(page).get().first() > 1 [
      #set text(8pt, fill: muted)
      #d.cover.title #h(1fr) #docref
    ]
  },
  footer: context [
    #set text(8pt, fill: muted)
    #d.cover.date #h(1fr) page #counter(page).display() of #counter(page).final().first()
  ],
)
#set text(font: "Libertinus Serif", size: 10pt, lang: "en")
#set par(justify: false)
// Headings stay with what follows them (no heading alone at a page foot) and are the PDF's
// bookmarks.
#show heading: set block(sticky: true)
#show heading.where(level: 1): set text(15pt)
#show heading.where(level: 1): set block(above: 1.2em, below: 0.8em)
#show heading.where(level: 2): set text(12pt)
#show heading.where(level: 2): set block(above: 1.1em, below: 0.6em)
#show heading.where(level: 3): set text(10.5pt)
// Bookmarks for the parts and chapters and their sections, not for every table heading.
#show heading.where(level: 3): set heading(bookmarked: false)
#set table(stroke: (x, y) => (bottom: 0.4pt + line-col), inset: (x: 4pt, y: 3pt))
#show table: set text(8.5pt)
// A row never splits across pages (the header row repeats on the next page instead).
#set table.cell(breakable: false)
#show figure: set block(breakable: false)
#show figure.caption: set text(9pt)

// A long hash or path breaks anywhere instead of overrunning the margin.
#let mono(s) = text(font: "DejaVu Sans Mono", size: 7.5pt, s.clusters().chunks(8).map(c => c.join()).join("\u{200B}"))
#let kv(rows, width: 38%) = table(
  columns: (width, 1fr),
  ..rows.map(r => (text(fill: muted, r.at(0)), r.at(1))).flatten()
)
#let items(rows) = kv(rows.map(i => (i.label, i.value)))
#let group-row(title, n) = table.cell(colspan: n, fill: rgb("#e8eaed"), strong(title))

#let verdict-table(groups, last) = table(
  columns: (auto, 1fr, auto, auto, auto, auto, 1fr),
  align: (left, left, right, right, right, left, left),
  table.header([*Rule*], [*Document, clause*], [*Value*], [*Limit*], [*Util.*], [*Status*], strong[#last]),
  ..groups.map(g => (
    (group-row(g.title, 7),) + g.rows.map(v => (
      v.rule_id,
      [#v.clause \ #text(fill: muted, v.quantity)],
      v.value, v.limit, v.utilisation,
      text(fill: verdict-col(v.status), weight: "bold", v.status),
      v.note,
    )).flatten()
  )).flatten()
)

#let runs-beyond(x) = if x != none [
  #x.count more runs lost wheel contact above #x.above_kmh km/h, speeds on which no verdict rests: counted per track class in the chapter, listed run by run (status `contact_lost`) in the bridge's CSV.
]

#let runs-table(rows) = table(
  columns: (auto, auto, auto, auto, 1fr),
  align: (left, right, right, right, left),
  table.header([*Track*], [*v (m/s)*], [*km/h*], [*Seed*], [*What happened*]),
  ..rows.map(r => (r.track, r.speed_m_per_s, r.speed_kmh, r.seed,
    if r.status == "contact_lost" [contact lost, #r.detail] else [#r.status: #r.detail])).flatten()
)

#let cover(findings, ok, what) = {
  v(1.2cm)
  text(22pt, weight: "bold", d.cover.title)
  v(0.4cm)
  text(11pt, fill: muted, what)
  if d.cover.description != none { v(0.3cm); d.cover.description }
  v(0.6cm)
  block(
    stroke: 1.5pt + (if ok { pass-col } else { fail-col }), radius: 4pt,
    inset: 8pt, width: 100%,
    [*Key findings* #for k in findings [ - #k ]],
  )
  v(0.6cm)
  table(
    columns: (30%, 1fr),
    inset: (x: 4pt, y: 6pt),
    ..d.cover.fields.map(i => (text(fill: muted, i.label), i.value)).flatten()
  )
  v(0.8cm)
  table(
    columns: (auto, 1fr, auto, 1fr),
    inset: (x: 4pt, y: 10pt),
    table.header([*Role*], [*Name*], [*Date*], [*Signature*]),
    ..d.signoff.map(s => (s.role, s.name, s.date, [])).flatten()
  )
  v(1fr)
  text(8.5pt, fill: muted)[Produced by #d.cover.produced_by.]
}

#let chapter(b) = [
  #pagebreak(weak: true)
  = #b.title
  #block(
    stroke: 1.5pt + verdict-col(b.verdict), radius: 4pt, inset: 8pt, width: 100%, breakable: false,
    [
      #text(14pt, weight: "bold", fill: verdict-col(b.verdict), b.verdict) \
      #b.headline
      #if b.governing != none {
        let g = b.governing
        set text(9pt)
        kv((
          ("Governing rule", [*#g.rule_id* (rule set #g.rule_set; kind #g.kind; confidence #g.confidence)#if g.refined [ #text(fill: fail-col, weight: "bold")[· refined value of the solution check used]]]),
          ("Document, edition, clause", [#g.document (#g.edition) #g.clause]),
          ("Value against limit", [*#g.value #g.relation #g.limit* (#g.quantity), utilisation #g.utilisation]),
          ("Speed, track, seed", [#g.speed, track #g.track, seed #g.seed]),
        ) + (if g.ties.len() > 0 { (("Tied with", g.ties.join("; ")),) } else { () }) + (
          ("Limited by", g.limited_by),
          ("Margin, limit and permissible speed", g.margin),
        ) + g.checks.map(i => (i.label, i.value)), width: 26%)
      }
      #if b.at_proposed_worst != none [
        #text(8.5pt, fill: muted)[Highest utilisation up to the margin × the proposed speed: #b.at_proposed_worst.]
      ]
    ],
  )
  #grid(
    columns: (1fr, 1fr), gutter: 12pt,
    [
      === Identification
      #items(b.identification)
      === Natural frequencies
      #items(b.frequencies)
    ],
    [
      === Inputs
      #items(b.inputs)
    ],
  )
  === Resonance speeds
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
    === Runs that did not complete normally
    #items(b.problems)
    #text(8pt, fill: muted)[Listed one by one in Appendix A. They give no number to any curve in the figures.]
  ]
  === Figures
  #for f in b.figures [
    #figure(image(f.file, width: 100%), caption: f.caption)
  ]
  === Jurisdiction
  #items(b.jurisdiction)
  #let lsv(v) = [
    === Verdict #v.which: #text(fill: verdict-col(v.verdict), v.verdict)
    #text(8.5pt, fill: muted)[#v.speed; #v.checked.#if v.worst != none [ Worst governing utilisation: #v.worst.]]
    #verdict-table(v.groups, "Note")
  ]
  #lsv(b.at_proposed)
  #if b.at_current != none { lsv(b.at_current) }
  #if b.side_by_side.len() > 0 [
    === Side by side: decisions that do not set the verdict
    #table(
      columns: (auto, auto, auto, auto, auto, 1fr),
      align: (left, right, right, left, left, left),
      table.header([*Basis*], [*Limit (km/h)*], [*Permissible (km/h)*], [*Limited by*], [*At proposed*], [*Governing*]),
      ..b.side_by_side.map(r => (r.basis, r.limit_kmh, r.permissible_kmh, r.limited_by, r.verdict, r.governing)).flatten()
    )
    #text(8pt, fill: muted)[Information only: none of these sets the permissible speed or the exit status.]
  ]
  #if b.screening.len() > 0 [
    === Screening at the proposed speed
    #table(
      columns: (auto, auto, auto, auto, 1fr),
      table.header([*Rule*], [*Set, clause*], [*Outcome*], [*Value vs limit*], [*Meaning*]),
      ..b.screening.map(r => (r.rule_id, [#r.rule_set #r.clause], r.outcome, r.value, r.meaning)).flatten()
    )
    #text(8pt, fill: muted)[A screening rule says whether a further analysis or check is needed; it never fails a bridge.]
  ]
  #if b.solution_check.len() > 0 [
    === Solution check
    #set text(8pt)
    #table(
      columns: (auto, 1fr, auto, auto, auto, auto, 1fr, auto, 1.3fr),
      align: (left, left, left, right, right, right, right, right, left),
      table.header([*Case*], [*Speed, track*], [*Quantity*], [*Assessed*], [*dt/2 (Δ)*], [*h/2 (Δ)*], [*Second refinement (Δ)*], [*Tol. %*], [*Outcome*]),
      ..b.solution_check.map(r => (r.case, [#r.at \ #text(fill: muted, r.resolution)], r.quantity, r.base, r.half_dt, r.half_h, r.finer, r.tolerance,
        text(fill: if r.converged { pass-col } else { fail-col }, r.outcome))).flatten()
    )
  ]
  #let band-table(t) = [
    #text(8.5pt, fill: muted)[#t.title.]
    #table(
      columns: (auto, auto, 1fr, auto, auto, auto, auto, auto, auto, auto, auto),
      align: (right, right, left, right, left, right, right, right, right, right, right),
      table.header([*km/h*], [*m/s*], [*Quantity*], [*Value*], [*Track*], [*Seed*], [*n*], [*min*], [*max*], [*mean*], [*sd*]),
      ..t.rows.map(r => (r.speed_kmh, r.speed_m_per_s, r.quantity, if r.governing { strong(r.value) } else { r.value }, r.track, r.seed, r.n, r.min, r.max, r.mean, r.sd)).flatten()
    )
  ]
  #if b.bands_proposed != none [
    === Characteristic values at the proposed speed
    #band-table(b.bands_proposed)
  ]
  #if b.bands_governing != none [
    === The governing quantity over the seeds, per speed
    #band-table(b.bands_governing)
  ]
  === Worst case of each rule over the assessed speeds
  #verdict-table(b.worst, "Where")
  #if b.not_applicable.len() > 0 [
    #text(8.5pt, fill: muted)[#b.not_applicable.len() rules of the applied rule sets apply at no swept speed of this bridge; Appendix B lists them once, with the reason.]
  ]
]

#let manifest() = [
  #kv(d.appendix.manifest.map(r => (r.label, mono(r.value))))
  #table(
    columns: (auto, 1fr),
    table.header([*Input file*], [*SHA-256*]),
    ..d.appendix.inputs.map(r => (mono(r.label), mono(r.value))).flatten()
  )
  #text(fill: muted)[Re-check with `spancheck verify results.json`: it re-hashes these files and re-runs a sample of the runs.]
]

#if only != none {
  // One bridge: the cover, its chapter and its runs.
  let b = d.bridges.find(x => x.id == only)
  cover((b.verdict + ". " + b.headline,), b.pass, "Bridge chapter: " + b.title + ". " + d.cover.subtitle + ".")
  chapter(b)
  if b.runs.len() > 0 or b.runs_beyond != none [
    #pagebreak(weak: true)
    = Appendix: runs that did not complete normally (#b.runs.len()#if b.runs_beyond != none [ listed])
    #if b.runs.len() > 0 { columns(2, gutter: 10pt, runs-table(b.runs)) }
    #runs-beyond(b.runs_beyond)
  ]
  [
    = Reproducibility manifest
    #manifest()
  ]
} else [
  #cover(d.key_findings, d.bridges_failed + d.bridges_out_of_scope == 0, d.cover.subtitle)
  #pagebreak()
  #outline(title: [Contents], depth: 2)
  #pagebreak()

  = 1. Executive summary
  #for s in d.executive_summary [ #par(s) ]
  == Recommended speed restrictions
  #for s in d.recommendations [ - #s ]
  #if d.invalid_bridges.len() > 0 [
    == Bridges not assessed (invalid entries)
    #for e in d.invalid_bridges [ - #raw(e) ]
  ]

  = 2. Inventory
  #text(fill: pass-col, weight: "bold")[#d.bridges_passed pass] · #text(fill: fail-col, weight: "bold")[#d.bridges_failed fail] · #text(fill: oos-col, weight: "bold")[#d.bridges_out_of_scope out of scope] at their proposed speed. Grouped by line, in chainage order; each bridge's chapter follows the design basis.
  #table(
    columns: (auto, 1fr, auto, auto, auto, auto, auto, 1.2fr, auto),
    align: (left, left, right, right, right, right, right, left, left),
    table.header([*Bridge*], [*Name*], [*km*], [*Span (m)*], [*f1 (Hz)*], [*Proposed (km/h)*], [*Permissible (km/h)*], [*Governing*], [*Verdict*]),
    ..d.summary.map(r => (
      if r.new_group and not (d.lines.len() == 1 and r.line == "") { (group-row(if r.line == "" [(no line)] else [#r.line], 9),) } else { () }
    ) + (
      r.id, r.name, r.chainage_km, r.span_m, r.f1_hz, r.proposed_kmh, r.permissible_kmh,
      [#r.governing_rule \ #text(fill: muted, r.governing)],
      text(fill: verdict-col(r.verdict), weight: "bold", r.verdict),
    )).flatten()
  )
  #for f in d.comparison [
    #figure(image(f.file, width: 100%), caption: f.caption)
  ]

  #pagebreak(weak: true)
  = 3. Design basis
  == 3.1 Rule sets applied
  #table(
    columns: (auto, 1fr, auto, auto, auto, auto),
    align: (left, left, left, right, left, left),
    table.header([*Rule set*], [*Document*], [*Edition*], [*Rules*], [*Confidence*], [*Role*]),
    ..d.basis.codes.map(c => (c.id, [#c.document \ #text(fill: muted, c.title)], c.edition, c.rules, c.confidence, c.role)).flatten()
  )
  #text(8.5pt, fill: muted)[Confidence: V2 two independent sources, V1 one source, U recollection (check before relying on it).]
  == 3.2 How the verdict and the permissible speed are decided
  #for s in d.basis.decision [ - #s ]
  == 3.3 Sweep and solver settings
  #items(d.basis.settings)
  == 3.4 Model, assumptions and limitations
  #items(d.basis.model)
  #text(8.5pt, fill: muted)[§ numbers refer to `docs/model.md` of spancheck.]
  === Assumptions
  #for s in d.basis.assumptions [ - #s ]
  === Limitations
  #for s in d.basis.limitations [ - #s ]
  == 3.5 Inputs
  === Bridges
  #table(
    columns: (auto, 1fr, auto, auto, auto, auto, auto, auto, auto, auto),
    align: (left, left, right, right, right, right, right, right, right, right),
    table.header([*Bridge*], [*Location*], [*L (m)*], [*E (GPa)*], [*I (m⁴)*], [*m (kg/m)*], [*ζ (%)*], [*h (m)*], [*f1/f2/f3 (Hz)*], [*km/h now / proposed*]),
    ..d.basis.bridges.map(b => (b.id, b.location, b.span_m, b.e_gpa, b.i_m4, b.mass_kg_per_m, b.damping_pct, b.element_m, b.frequencies_hz, b.speeds_kmh)).flatten()
  )
  === Train
  #table(
    columns: (auto, 1fr, auto, auto, auto, auto, auto),
    align: (left, left, left, right, right, right, right),
    table.header([*Train*], [*Name*], [*Composition*], [*Axles*], [*Length (m)*], [*Load (kN)*], [*Lc (m)*]),
    ..d.basis.trains.map(t => (t.id, t.name, t.composition, t.axles, t.length_m, t.load_kn, t.lc_m)).flatten()
  )
  #for v in d.basis.vehicles [
    === Vehicle #v.title
    #items(v.rows)
  ]
  #if d.basis.tracks.len() > 0 [
    === Track classes
    #table(
      columns: (auto, 1fr, 1fr, 1fr, 1fr),
      table.header([*Track*], [*Name*], [*Rails*], [*Foundation (per rail)*], [*Under the beam*]),
      ..d.basis.tracks.map(t => (t.id, t.name, t.rail, t.foundation, t.beam)).flatten()
    )
  ]
  == 3.6 Input caveats
  #if d.basis.caveats.len() == 0 [None found in the data.]
  #kv(d.basis.caveats.map(c => (c.subject, c.text)), width: 26%)
  #if d.basis.seed_paper != none [
    #let s = d.basis.seed_paper
    == 3.7 Comparison with the seed paper (Tables 5–6)
    #s.detection
    #table(
      columns: (auto, auto, auto, auto, auto, auto, auto, auto, auto, 1fr),
      align: (left, right, right, right, right, right, right, right, right, left),
      table.header([*Bridge*], [*L (m)*], [*f1 (Hz)*], [*paper*], [*diff.*], [*f1·Lc/4 (m/s)*], [*paper*], [*S1*], [*paper*], [*Observed peaks, m/s (n)*]),
      ..s.table5.map(r => (r.bridge, r.span_m, r.f1_hz, r.f1_paper_hz, r.f1_diff, r.v4_m_per_s, r.v4_paper_m_per_s, r.s1, r.s1_paper, r.observed)).flatten()
    )
    #table(
      columns: (auto, auto) + s.table6_codes.map(c => 1fr) + (1.4fr,),
      align: (left, right) + s.table6_codes.map(c => right) + (left,),
      table.header([*Bridge*], [*L (m)*], ..s.table6_codes.map(c => strong(c)), [*Largest of the sweep*]),
      ..s.table6.map(r => (r.bridge, r.span_m) + r.codes + (r.max_sweep,)).flatten()
    )
    #for n in s.notes [ - #n ]
  ]

  #for b in d.bridges [ #chapter(b) ]

  #pagebreak(weak: true)
  = Appendix A. Runs that did not complete normally
  #if d.appendix.runs.len() == 0 [Every run completed normally.]
  #if d.appendix.runs.len() > 0 [Listed one by one: every run that diverged or failed, and every run that lost wheel contact at a speed the bridge's verdict rests on (up to the margin × the proposed speed, and the governing speed); runs that lost contact at other speeds are counted, and listed in the bridge's CSV.]
  #for r in d.appendix.runs [
    == #r.id (#r.rows.len() runs#if r.beyond != none [ listed])
    #if r.rows.len() > 0 { columns(2, gutter: 10pt, runs-table(r.rows)) }
    #runs-beyond(r.beyond)
  ]

  #pagebreak(weak: true)
  = Appendix B. Rules not applicable
  #text(fill: muted)[Rules of the applied rule sets that apply at no swept speed of the bridges named, each listed once with the reason.]
  #table(
    columns: (auto, 1fr, auto),
    table.header([*Rule*], [*Reason*], [*Bridges*]),
    ..d.appendix.not_applicable.map(r => (r.rule_id, r.reason, r.bridges)).flatten()
  )

  = Appendix C. Reproducibility manifest
  #manifest()
]

// The one source of the fixture's libraries. The tests only configure the fixture; nothing is
// compiled.

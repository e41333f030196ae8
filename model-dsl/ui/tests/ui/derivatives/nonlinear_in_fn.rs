// A derivative passed to a user `fn` whose body uses it nonlinearly is reported at the call in
// the equation, naming the function.

model_dsl::model! {
    pub model Oscillator {
        params { m, k }
        states { x, v }

        fn square(a) { a * a }

        der(x) == v;
        m * square(der(v)) == -k * x;
    }
}

fn main() {}

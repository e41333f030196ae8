// An `include` of a file that does not exist is reported at the path.

model_dsl::model! {
    include "no_such_file.ctc";

    pub model Oscillator {
        params { m, k }
        states { x, v }

        der(x) == v;
        m * der(v) == -k * x;
    }
}

fn main() {}

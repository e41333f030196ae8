// When the only equation using an unknown has an error, only that error is reported: the
// unknown is not also called unused.

model_dsl::model! {
    pub model Hitched {
        params { m1, m2, k }
        states { y, vy }
        unknowns { F }

        der(y) == vy;
        m1 * der(vy) == -k * y;
        m2 * der(vy) == F * damping;
    }
}

fn main() {}

#include "ui/study_dialog.h"

#include <QDialogButtonBox>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QSortFilterProxyModel>
#include <QStandardItemModel>
#include <QTableView>
#include <QVBoxLayout>

namespace ui {

namespace {
QString Qs(const std::string& s) { return QString::fromStdString(s); }
// A DICOM date (YYYYMMDD) as YYYY-MM-DD; anything else as it is.
QString Date(const std::string& d) {
  if (d.size() != 8) return Qs(d);
  return Qs(d.substr(0, 4) + "-" + d.substr(4, 2) + "-" + d.substr(6, 2));
}
}  // namespace

StudyDialog::StudyDialog(const std::vector<codec::StudyEntry>& studies, QWidget* parent)
    : QDialog(parent) {
  setWindowTitle("Studies on the server");
  const QStringList columns = {"Patient", "ID", "Date", "Modality", "Study", "Series", "Files"};
  model_ = new QStandardItemModel(0, columns.size(), this);
  model_->setHorizontalHeaderLabels(columns);
  for (const codec::StudyEntry& st : studies)
    for (const codec::SeriesEntry& se : st.series) {
      QList<QStandardItem*> row;
      for (const QString& text :
           {Qs(st.patientName), Qs(st.patientId), Date(st.studyDate),
            Qs(se.modality.empty() ? st.modalities : se.modality), Qs(st.description),
            Qs(se.description)})
        row.push_back(new QStandardItem(text));
      auto* files = new QStandardItem;
      files->setData(static_cast<int>(se.instances), Qt::DisplayRole);  // sorts as a number
      row.push_back(files);
      for (QStandardItem* item : row) item->setEditable(false);
      row.front()->setData(static_cast<int>(series_.size()), Qt::UserRole);
      model_->appendRow(row);
      series_.push_back(se);
    }
  proxy_ = new QSortFilterProxyModel(this);
  proxy_->setSourceModel(model_);
  proxy_->setFilterKeyColumn(-1);  // any column
  proxy_->setFilterCaseSensitivity(Qt::CaseInsensitive);
  table_ = new QTableView;
  table_->setModel(proxy_);
  table_->setSortingEnabled(true);
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->setSelectionMode(QAbstractItemView::SingleSelection);
  table_->horizontalHeader()->setStretchLastSection(true);
  table_->sortByColumn(2, Qt::DescendingOrder);  // newest studies first
  filter_ = new QLineEdit;
  filter_->setPlaceholderText("filter: patient, id, date, modality, description");
  connect(filter_, &QLineEdit::textChanged, this, &StudyDialog::setFilter);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Open | QDialogButtonBox::Cancel);
  connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
  connect(table_, &QTableView::doubleClicked, this, &QDialog::accept);
  auto* layout = new QVBoxLayout(this);
  layout->addWidget(filter_);
  layout->addWidget(table_);
  layout->addWidget(buttons);
  resize(900, 420);
  if (proxy_->rowCount() > 0) select(0);
}

int StudyDialog::visibleRows() const { return proxy_->rowCount(); }

void StudyDialog::setFilter(const QString& text) {
  if (filter_->text() != text) filter_->setText(text);
  proxy_->setFilterFixedString(text);
}

void StudyDialog::select(int row) { table_->selectRow(row); }

void StudyDialog::sortBy(int column, Qt::SortOrder order) { table_->sortByColumn(column, order); }

QString StudyDialog::cell(int row, int column) const {
  return proxy_->data(proxy_->index(row, column)).toString();
}

bool StudyDialog::chosen(std::string* seriesUid, int* volumeIndex) const {
  const QModelIndexList rows = table_->selectionModel()->selectedRows();
  if (rows.isEmpty()) return false;
  const QModelIndex source = proxy_->mapToSource(rows.front());
  const int k = model_->item(source.row(), 0)->data(Qt::UserRole).toInt();
  *seriesUid = series_[k].uid;
  *volumeIndex = series_[k].index;
  return true;
}

}  // namespace ui
